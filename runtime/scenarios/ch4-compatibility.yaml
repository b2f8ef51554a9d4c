# S4-4 (thesis Figure 4.11; THESIS-SPEC C.6, B.6, B.3): the original AHIC (C.2) with the task-
# compatibility index as an optimisation additional task (2.4.15-2.4.16): the tip held at X_c = 1.5 m
# pressing -100 N along Y_c (ch4-hold.pptf); the arm's self-motion maximises the force transfer
# ratio along u = Y (phi = alpha^2 = 1 / (u^T J J^T u)), so the torque the contact force needs
# (J^T F) falls. The optimal force direction is the major axis of the force ellipsoid
# F^T (J J^T) F = 1, the eigenvector of J J^T's smallest eigenvalue (B.6, a thesis error: it says
# largest); runtime/scenarios/ch4.py's `compatibility` measure reports alpha^2 along u and |tau|.
# Arm, {C}, floor, gains and plant as ch4-jla.yaml; lambda = 10 as ch4-moca.yaml (the off variant
# then stays where it started).
# Chosen (the thesis gives neither K_z nor W_c of an optimisation task, Q-27): opt_kz 2 1/s (the
# reconfiguration takes about 2 s, visible as in Figure 4.11), opt_w 100 (a tenth of W_e: the index
# moves the self-motion, not the main task); the configuration controller's main rows (which define
# N_e) x and y only (avoidance wp [1, 1, 0], wo 0). The floor is 0.75 m below the base ({C} at
# (0, -0.75)) and the tip held at X_c = 0.8 m, starting at the tool angle q1 + q2 + q3 = -40 deg (q =
# 20.72, -133.01, 72.29 deg, elbow up, alpha^2 = 1.26): the stationarity condition N_e^T dphi/dq = 0
# the task drives to holds at the minima of phi along the self-motion too, and the nearest stationary
# point from here is the maximum (alpha^2 = 1.46 at about -95 deg, every link above the floor). From
# the thesis' (1.5, 0) on the floor y = 0 the nearest one is a minimum (alpha^2 0.30 -> 0.28).
scenario: ch4-compatibility
description: S4-4 AHIC (C.2) + task compatibility along Y, tip held with -100 N; alpha^2 rises, torque falls
robot: robots/planar3_ch4.yaml
task: ch4-hold.pptf
duration_s: 4
initial: {q_deg: [20.71832384, -133.01240414, 72.2940803]}
cframe: {origin: [0, -0.75, 0], rpy_deg: [0, 0, 0]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 1, 0], stiffness: 10000}
plant: {model: dynamic, rate_hz: 4000, friction: false, actuators: false, encoders: false}
sensor: {filter: none, adc: false}
controller: {mode: original, rate_hz: 1000, lambda: 10, wp: [1000, 1000, 0], wo: 0, wv: 1, jla: {enabled: false}}
avoidance: {opt: compatibility, opt_u: [0, 1, 0], opt_kz: 2, opt_w: 100, wp: [1, 1, 0], wo: [0, 0, 0],
            self_collision: false}
variants:
  compat_off: {avoidance: {opt: none}}
  compat_on: {}
plot: force
measure: [joints, errors, compatibility]
