# S4-3 (thesis Figure 4.10; THESIS-SPEC C.6, B.5, A.7): the original AHIC (C.2) with moving obstacle
# collision avoidance (MOCA) on the planar arm: the tip held at X_c = 1.5 m pressing -100 N along
# Y_c (ch4-hold.pptf), a disc coming at the elbow along the self-motion's direction there. The main task is reached within a short
# time, the arm then stays still until the disc enters the rows' range (gap < SOI - radius), and the
# self-motion takes link 2 out of its way. Arm, {C}, floor, gains and plant as ch4-jla.yaml.
# Chosen (not in the thesis, Q-33): the disc radius 80 mm, SOI 200 mm, moving along d = (0.734,
# -0.679), the elbow's velocity under the self-motion N_e at the initial configuration, from 0.45 m
# before the elbow to 0.07 m before it (an overlap of 60 mm without avoidance) between 1 s and 4 s
# (0.13 m/s), then held; W_c 1000, kv_ca 20 1/s, repulsion 1 1/s. The RR's velocity damping
# lambda = 10 (5.4.3) keeps the arm still after the force is built: the C.2 scheme without it leaves
# the null-space rate of that transient uncontrolled (B.7; ch4-self-motion shows it).
scenario: ch4-moca
description: S4-3 AHIC (C.2) + moving obstacle avoidance, tip held at X_c with -100 N; collision without, none with
robot: robots/planar3_ch4.yaml
task: ch4-hold.pptf
duration_s: 6
initial: {q_deg: [47.23211105, -56.2510114, -50.98109965]}
cframe: {origin: [0, 0, 0], rpy_deg: [0, 0, 0]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 1, 0], stiffness: 10000}
plant: {model: dynamic, rate_hz: 4000, friction: false, actuators: false, encoders: false}
sensor: {filter: none, adc: false}
controller: {mode: original, rate_hz: 1000, lambda: 10, wp: [1000, 1000, 0], wo: 0, wv: 1, jla: {enabled: false}}
obstacles:
  - name: disc
    sphere: {center: [0.1787, 0.8568, 0], radius: 0.08}
    soi: 0.20
    path: {knots: [[1.0, [0, 0, 0]], [4.0, [0.2789, -0.2580, 0]]]}
avoidance: {wc_mode: fixed, wc: 1000, kv_ca: 20, repulsion: 1.0, self_collision: false}
variants:
  moca_off: {avoidance: {avoidance: false}}
  moca_on: {}
plot: force
measure: [joints, errors, null_space]
