# S4-1 (thesis Section 4.3.2.3, Figure 4.8; THESIS-SPEC C.2, C.3, C.6): the original AHIC with computed
# torque (C.2) on the 3R planar arm, joint-limit avoidance off and on (JLA limit q3,min = -80 deg).
# From the thesis: l = 0.75/0.75/0.5 m, m^d 1, b^d 120, k^d 3600 on X_c, m^d 1, b^d 120 on the
# force-controlled Y_c (Q-34: implied equal), K_e = 10 000 N/m, f^d = -100 N along Y_c (pressing).
# Chosen (the thesis gives none of it, Q-33):
# - robot robots/planar3_ch4.yaml: planar3 (vertical plane, gravity -y0) with q3's hard limit at
#   -120 deg (Chapter 2's -75 deg would stop the JLA-off run, which must pass -100 deg).
# - {C} = the base axes at the floor y0 = 0 (horizontal surface, outward normal +y0 = +Y_c, so gravity
#   points into the surface along -Y_c); the tip starts on it at (1.5, 0) with zero force, tool angle
#   q1 + q2 + q3 = -60 deg (elbow up: q = 47.23, -56.25, -50.98 deg).
# - path: X_c from 1.5 m to 0.55 m in 4 s while the force builds to -100 N (the runtime's fifth-order
#   rest-to-rest segment, not the thesis' constant-velocity interpolation), held to 5 s: the fold
#   drives q3 past -100 deg without JLA.
# - weights: W_e = 1000 on X, Y (orientation and z rows off: the planar main task is 2-D, r = 1),
#   W_v = 1; JLA (2.4.4, 5.2.5) limit = the hard limit + margin 40 deg = -80 deg, buffer 5 deg,
#   W_0 1000, Kp 100, Kv 20; controller 1 kHz (the thesis' planar runs are continuous), plant RK4
#   at 4 kHz, ideal sensor (no filter, no ADC), no joint friction (none given for this arm).
scenario: ch4-jla
description: S4-1 AHIC (C.2) + JLA on the planar arm, q3,min = -80 deg; JLA off drives q3 below -100 deg
robot: robots/planar3_ch4.yaml
task: ch4-slide.pptf
duration_s: 5
initial: {q_deg: [47.23211105, -56.2510114, -50.98109965]}
cframe: {origin: [0, 0, 0], rpy_deg: [0, 0, 0]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 1, 0], stiffness: 10000}
plant: {model: dynamic, rate_hz: 4000, friction: false, actuators: false, encoders: false}
sensor: {filter: none, adc: false}
controller: {mode: original, rate_hz: 1000, lambda: 0, wp: [1000, 1000, 0], wo: 0, wv: 1,
             jla: {enabled: true, margin_deg: 40, buffer_deg: 5, w0: 1000, kp: 100, kv: 20}}
variants:
  jla_off: {controller: {jla: {enabled: false}}}
  jla_on: {}
plot: force
measure: [joints, errors]
