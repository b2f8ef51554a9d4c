# S3-2 (Section 3.3.2.3, Figure 3.13): both sub-tasks along the A.2 line, fixed W_v = I_7 and 20 I_7.
# The final pose drives the arm towards a poorly conditioned posture; the thesis reports Cond_max 403
# (W_v = I) and 105 (W_v = 20 I) without saying of which matrix or in which units (Q-24): ours is the
# condition number of [J_P; J_O] with J_P in m/rad, along the run.
scenario: ch3-conditioning
kind: configuration-control
description: S3-2 line trajectory with both sub-tasks, W_v = I_7 against W_v = 20 I_7 (Figure 3.13)
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
trajectory:
  duration_s: 10                 # the thesis gives none: as ch3-tracking
  position_mm: [500, 500, 1102.3]
  rotation: [[0.7071, 0, 0.7071], [0, 1, 0], [-0.7071, 0, 0.7071]]
settings:
  # W_P = W_O = 400 (m, rad) is our one calibration of the thesis' unstated weights (Q-9), chosen so
  # that W_v = I gives the thesis' Cond_max of 403 along this 10 s line (a sweep: W = 100 -> 155,
  # 300 -> 316, 400 -> 390, 1000 -> 802); W_v = 20 I is then what it gives (summary.json: cond_max)
  wp: 400
  wo: 400
  kpp: 10
  kpo: 10
  wv_mode: fixed
  jla: false
  self_collision: false     # S3-1..S3-4 have no SCA (Sec. 3.3.2.3); the self gaps are still measured
variants:
  wv=1: {settings: {wv: 1}, thesis: {cond_max: 403}}
  wv=20: {settings: {wv: 20}, thesis: {cond_max: 105}}
