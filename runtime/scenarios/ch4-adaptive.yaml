# S4-7 (thesis Figures 4.17-4.18; THESIS-SPEC C.6, C.5): the adaptive AHIC (C.5: the ACT and reference
# of C.4, tau = Y(q, qd, qd_r, qdd_r) a^ - K_D s - J^T F^ (4.3.16), a^-dot = -Gamma Y^T s (4.3.19), Y
# the generated regressor over the base inertial parameters) with a tool-orientation additional
# task: Z = q3 held at -85 deg (Q-39 is read as the joint angle: Z = c^T q with c = (0, 0, 1), the
# joint-combination task of the configuration control, Zdot_r = angle_k (Z^d - Z)). The tip starts on
# the surface at (X = 1, Y = 1) with zero force, holds X_c and builds -100 N along Y_c.
# Variants: task_off (q3 unrestricted: the self-motion is left to the reference's W_v), task_on.
# Chosen (not in the thesis, Q-33, Q-35, Q-37):
# - the surface a vertical wall x0 = 1 m ({C} = Rz(90 deg) at (1, 1): X_c = +y0 along the wall,
#   Y_c = -x0 its outward normal, towards the arm; gravity along -X_c, in the wall's plane), so every
#   link is on the arm's side of it; q0 = 89.39, -47.57, -71.81 deg (tool angle -30 deg, elbow up).
# - the controller's initial parameters the robot file's with every link mass and first moment
#   +30 % (the error of adaptive-7dof), Gamma 5 I (SI units of each base parameter), the projection
#   box |a^_k - a^_k(0)| <= 2 |a^_k(0)| + 0.5 (as adaptive-7dof.yaml); Lambda_x 10 1/s, K_D 50 N m s/rad (as
#   ch4-self-motion.yaml); angle_w 1000 (= W_e), angle_k 10 1/s; the configuration control's main
#   rows x and y (wp [1, 1, 0], wo 0) for N_e and the reference.
# - arm, impedance, K_e, plant: as ch4-jla.yaml.
scenario: ch4-adaptive
description: S4-7 adaptive AHIC (C.5) holding q3 = -85 deg (task off / on) while pressing -100 N on a wall
robot: robots/planar3_ch4.yaml
task: ch4-hold.pptf
duration_s: 5
initial: {q_deg: [89.3881801, -47.5734825, -71.81469759]}
cframe: {origin: [1, 1, 0], rpy_deg: [0, 0, 90]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 1, 0], stiffness: 10000}
plant: {model: dynamic, rate_hz: 4000, friction: false, actuators: false, encoders: false}
sensor: {filter: none, adc: false}
controller: {mode: slotine-li, rate_hz: 1000, wp: [1000, 1000, 0], wo: 0, wv: 1, lambda_x: 10, kd: 50,
             gamma: 5, theta: {mass_scale: 1.3, first_moment_scale: 1.3}, projection: {relative: 2, absolute: 0.5}}
avoidance: {wp: [1, 1, 0], wo: [0, 0, 0], self_collision: false, angle_c: [0, 0, 1], angle: -1.4835298641951802,
            angle_w: 1000, angle_k: 10}
variants:
  task_off: {avoidance: {angle_c: null}}
  task_on: {}
plot: force
measure: [joints, errors, adaptive]
