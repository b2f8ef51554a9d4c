# S3-3 (Section 3.3.2.3, Figure 3.14): fixed W_v against W_v proportional to 1/sigma_min of the
# main-task Jacobian [J_P; J_O] (THESIS-SPEC A.3). Acceptance: the time-varying W_v gives small
# errors far from the singularity and adequate damping near it.
scenario: ch3-robustness
kind: configuration-control
description: S3-3 fixed W_v = 1 against W_v = c / sigma_min (Figure 3.14)
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
trajectory:
  duration_s: 10                 # as ch3-conditioning
  position_mm: [500, 500, 1102.3]
  rotation: [[0.7071, 0, 0.7071], [0, 1, 0], [-0.7071, 0, 0.7071]]
settings:
  wp: 400
  wo: 400
  kpp: 10
  kpo: 10
  jla: false
  self_collision: false     # S3-1..S3-4 have no SCA (Sec. 3.3.2.3); the self gaps are still measured
variants:
  fixed: {settings: {wv_mode: fixed, wv: 1}}
  # the thesis gives no c nor cap (Q-11): c = 0.0337 makes W_v = 0.1 at q_iso's sigma_min = 0.337
  # (ten times less damping than the fixed W_v = 1 where the arm is well conditioned), and W_v rises to
  # the cap 20 (S3-2's larger value) as sigma_min falls to 0.0017
  time-varying: {settings: {wv_mode: time-varying, wv_c: 0.0337, wv_max: 20}}
thesis: {acceptance: "W_v proportional to 1/sigma_min beats fixed W_v"}
