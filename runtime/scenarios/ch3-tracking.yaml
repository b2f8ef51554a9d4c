# S3-1 (Section 3.3.2.3, Figure 3.12): the A.2 straight line with one main sub-task only. Kinematic
# simulation of the velocity-level configuration control (3.3.7-3.3.11), Euler steps of 10 ms, from
# the isotropic configuration with q1 = 0 (its tool pose is the thesis' printed initial pose).
# Acceptance: the kept sub-task is tracked, its small errors due only to W_v; the other is free.
scenario: ch3-tracking
kind: configuration-control
description: S3-1 line trajectory with one main sub-task, position only (W_O = 0) or orientation only (W_P = 0) (Figure 3.12)
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}   # q_iso, q1 = 0 (THESIS-SPEC 0.2 [V])
trajectory:
  # the thesis gives no duration: 10 s, a tool speed of 0.053 m/s (0.53 m of travel) and 0.93 rad of
  # rotation, slow enough for K = 10 1/s to keep the lag K^-1 v at 5 mm, the pace of the hardware runs
  duration_s: 10
  position_mm: [500, 500, 1102.3]                                     # A.2 final position
  rotation: [[0.7071, 0, 0.7071], [0, 1, 0], [-0.7071, 0, 0.7071]]    # A.2 final rotation R_y(45 deg)
settings:
  # the thesis gives none of W_P, W_O, K_pp, K_po nor their units (Q-9, Q-2). Units here: m and rad,
  # so [J_P; J_O] has singular values 0.337 (x3) and 1.53 (x3) at q_iso. W_P = W_O = 400 with W_v = 1
  # is the calibration chosen once for the S3 scenarios (see ch3-conditioning); K = 10 1/s.
  wp: 400
  wo: 400
  kpp: 10
  kpo: 10
  wv_mode: fixed
  wv: 1
  jla: false
  self_collision: false     # S3-1..S3-4 have no SCA (Sec. 3.3.2.3); the self gaps are still measured
variants:
  position-only: {settings: {wo: 0}}
  orientation-only: {settings: {wp: 0}}
thesis: {acceptance: "the kept sub-task tracked, small errors caused only by W_v"}
