# S4-5 (thesis Figures 4.12-4.13; THESIS-SPEC C.6, C.2 (4.3.5b, 4.3.6b, 4.3.9)): the original AHIC
# (C.2) with a force-controlled additional task. Main task: the tip held at X_c = 1.5 m pressing
# -100 N along Y_c on the floor (surface 1, ch4-hold.pptf). Additional task: the point Z = joint 3
# (the origin of link frame 3, between links 2 and 3) pushes +100 N along Y_c1 = +y0 on a second
# compliant surface, a ceiling above it (outward normal -y0, so the force along the normal, the
# task's force_n, is -100 N: pressing). Joint 3 starts 0.116 m below the ceiling, not in contact;
# in free motion the force-controlled axis approaches with the bounded velocity of (4.2.24-4.2.26),
# |Zdot| < |F^d| / b^d = 100 / 120 = 0.83 m/s (THESIS-SPEC C.3).
# Arm, {C}, floor, impedance, gains and plant as ch4-jla.yaml.
# Chosen (not in the thesis, Q-38): the additional task 1-D (along Y_c1 only: with the 2-D main task
# it uses the arm's one redundant degree of freedom), m^d 1, b^d 120 as the main task's force axis;
# the ceiling at y0 = 0.47 m, stiffness 10 000 N/m (K_e of surface 1), no damping; W_c 1000 (= W_e);
# the start at the tool angle q1 + q2 + q3 = -45 deg (q = 54.03, -73.77, -25.25 deg, elbow up): with
# the tip held at (1.5, 0) joint 3 moves on a circle of radius l3 = 0.5 m about it, so it can rise to
# y0 = 0.5 m at most, and it starts at (1.146, 0.354).
scenario: ch4-force-task
description: S4-5 AHIC (C.2), -100 N at the tip on the floor and +100 N at joint 3 on a ceiling (force-controlled additional task)
robot: robots/planar3_ch4.yaml
task: ch4-hold.pptf
duration_s: 4
initial: {q_deg: [54.02667992, -73.77481537, -25.25186455]}
cframe: {origin: [0, 0, 0], rpy_deg: [0, 0, 0]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 1, 0], stiffness: 10000}
  contact2:
    body: 3
    point: [0, 0, 0]
    surface: {point: [0, 0.47, 0], normal: [0, -1, 0], stiffness: 10000, damping: 0}
    task: {m: 1, b: 120, k: 3600, force_n: -100, select: 0, weight: 1000}
plant: {model: dynamic, rate_hz: 4000, friction: false, actuators: false, encoders: false}
sensor: {filter: none, adc: false}
controller: {mode: original, rate_hz: 1000, lambda: 0, wp: [1000, 1000, 0], wo: 0, wv: 1, jla: {enabled: false}}
plot: force
measure: [joints, errors, contact2]
