# S3-4 (Section 3.3.2.3, Figure 3.15): both sub-tasks along the A.2 line, joint-limit avoidance with
# q4,min = 80 deg (the thesis' simulation limit). Acceptance: without JLA q4 reaches a minimum of 67 deg;
# with it q4 >= 80 deg throughout, and the errors converge to small values after a short transient.
scenario: ch3-jla
kind: configuration-control
description: S3-4 line trajectory without and with joint-limit avoidance, q4 >= 80 deg (Figure 3.15)
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
trajectory:
  duration_s: 10
  settle_s: 2                    # the final pose held for 2 s, so the errors' convergence shows
  position_mm: [500, 500, 1102.3]
  rotation: [[0.7071, 0, 0.7071], [0, 1, 0], [-0.7071, 0, 0.7071]]
settings:
  wp: 400
  wo: 400
  kpp: 10
  kpo: 10
  wv_mode: fixed
  wv: 1
  self_collision: false          # S3-1..S3-4 have no SCA (Sec. 3.3.2.3); the self gaps are still measured
  # only q4's limit, as in the thesis' simulation: the others out of reach (the robot's +-170 deg and
  # the hardware's q2 <= +35 deg would hold q2, q3 and q6 too and the main task could not be met);
  # JLA (2.4.4) with the planar
  # buffer tau = 5 deg (the thesis gives no 3-D values, Q-12), W_0 = 1000 (2.5 W_P: the limit
  # outranks the main task) and Zdot_r = 10 (q_m - q) (K_c = K_pp)
  jla_lower_deg: [-360, -360, -360, 80, -360, -360, -360]
  jla_upper_deg: [360, 360, 360, 360, 360, 360, 360]
  jla_buffer_deg: 5
  jla_w0: 1000
  jla_kc: 10
variants:
  jla_off: {settings: {jla: false}, thesis: {q4_min_deg: 67}}
  jla_on: {settings: {jla: true}, thesis: {q4_min_deg: ">= 80"}}
