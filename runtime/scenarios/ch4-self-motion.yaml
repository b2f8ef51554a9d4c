# S4-6 (thesis Figures 4.15-4.16; THESIS-SPEC C.6, C.2, C.4): self-motion after an evasion. The tip
# rests on the floor at (1.5, 0) with zero force, holds X_c and builds -100 N along Y_c
# (ch4-hold.pptf); a disc comes at the elbow along its self-motion direction, the collision rows make
# the arm evade through the null space, and the disc goes back where it came from. The summary's
# null_space_rate_final is |N_e^T qd| over the last 0.5 s. After it has
# cleared, the original AHIC with computed torque (C.2: acceleration-level RR, no velocity damping,
# lambda 0) keeps the null-space rate it had (uncontrolled self-motion, Fig 4.15b); the AHIC with
# self-motion stabilisation (C.4: the ACT integrated (4.3.10), the reference rate qd_r by the
# velocity-level configuration control (2.3.19), its derivative (4.3.4), tau = M qdd_r + C qd_r + G
# - K_D s - J^T F, 4.3.14; with the plant's parameters, gamma 0) damps it (Fig 4.16).
# Arm, {C}, floor, impedance and plant as ch4-moca.yaml (its choices stated there); the disc (radius
# 80 mm, SOI 200 mm) moves along the same line d, smoothly: 0.26 m before the elbow + 0.19 m sin(2 pi
# 0.125 t - 90 deg), i.e. from 0.45 m before it at t = 0 to 0.07 m at 4 s and back to 0.45 m at 8 s
# (its rows are off again from about 5 s). Smooth, and with Colbaugh's weight (3.3.16, k = 3 m^2:
# W_c ~ 1000 at a 50 mm gap, 0 at the SOI), because a kink in the disc's path or a row switching on
# at full weight makes the velocity-level reference qd_r of C.4 jump (with a piecewise-linear path
# and W_c fixed 1000 the stabilised run lost contact at the disc's stop, |qd| ~ 40 rad/s).
# Chosen (the thesis gives none, Q-35): Lambda_x 10 1/s, K_D 50 N m s/rad on every joint (a time
# constant M/K_D of about 0.1 s for the planar arm's joint inertias of 1-6 kg m^2).
scenario: ch4-self-motion
description: S4-6 self-motion after an evasion, C.2 (uncontrolled) vs C.4 (stabilised)
robot: robots/planar3_ch4.yaml
task: ch4-hold.pptf
duration_s: 9
initial: {q_deg: [47.23211105, -56.2510114, -50.98109965]}
cframe: {origin: [0, 0, 0], rpy_deg: [0, 0, 0]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 1, 0], stiffness: 10000}
plant: {model: dynamic, rate_hz: 4000, friction: false, actuators: false, encoders: false}
sensor: {filter: none, adc: false}
controller: {mode: original, rate_hz: 1000, lambda: 0, wp: [1000, 1000, 0], wo: 0, wv: 1,
             lambda_x: 10, kd: 50, gamma: 0, theta: plant}
obstacles:
  - name: disc
    sphere: {center: [0.3182, 0.7277, 0], radius: 0.08}
    soi: 0.20
    path: {amplitude: [0.1395, -0.1290, 0], frequency_hz: 0.125, phase_deg: -90}
avoidance: {wc_mode: colbaugh, colbaugh_k: 3, kv_ca: 20, repulsion: 1.0, self_collision: false, wp: [1, 1, 0], wo: [0, 0, 0]}
variants:
  ahic: {controller: {jla: {enabled: false}}}
  stabilised: {controller: {mode: slotine-li}}
plot: force
measure: [joints, errors, null_space]
