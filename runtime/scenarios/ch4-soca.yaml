# S4-2 (thesis Figure 4.9; THESIS-SPEC C.6, B.5, A.7): the original AHIC (C.2) on the planar arm with
# static obstacle collision avoidance (SOCA): the collision rows of ca_rows (level 1, the acceleration-
# level rows of the RR: 3.3.15 with the A.7 bias) as additional tasks; off: the gaps only measured.
# The task, arm, {C}, gains and plant are ch4-jla.yaml's (its choices stated there), without JLA.
# Chosen (the thesis gives neither the obstacle's position nor its size, Q-33): a sphere (a circle in
# the plane of motion) of radius 80 mm at (0.15, 0.80) m, SOI 200 mm, on the elbow's way in the
# JLA-free slide (without avoidance the elbow's capsules overlap it by 51 mm from about 2.5 s). W_c fixed
# 1000 (the order of W_e), kv_ca 20 1/s, repulsion 1 1/s (as force-avoidance.yaml); self-collision
# rows off (links 1 and 3 never come near).
scenario: ch4-soca
description: S4-2 AHIC (C.2) + static obstacle avoidance on the planar arm; collision without, none with
robot: robots/planar3_ch4.yaml
task: ch4-slide.pptf
duration_s: 5
initial: {q_deg: [47.23211105, -56.2510114, -50.98109965]}
cframe: {origin: [0, 0, 0], rpy_deg: [0, 0, 0]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 1, 0], stiffness: 10000}
plant: {model: dynamic, rate_hz: 4000, friction: false, actuators: false, encoders: false}
sensor: {filter: none, adc: false}
controller: {mode: original, rate_hz: 1000, lambda: 0, wp: [1000, 1000, 0], wo: 0, wv: 1, jla: {enabled: false}}
obstacles:
  - name: disc
    sphere: {center: [0.15, 0.80, 0], radius: 0.08}
    soi: 0.20
avoidance: {wc_mode: fixed, wc: 1000, kv_ca: 20, repulsion: 1.0, self_collision: false}
variants:
  soca_off: {avoidance: {avoidance: false}}
  soca_on: {}
plot: force
measure: [joints, errors]
