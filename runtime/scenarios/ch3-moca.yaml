# S3-5 / S3-6 (Section 3.3.3, Figures 3.17, 3.18): moving-object collision avoidance while the tool
# holds its position (orientation free: "the main task consists of keeping the position of the
# end-effector constant"), W_c fixed at three values or time-varying by (3.3.16) (Colbaugh, k = 0.01).
# Acceptance: W_c too small -> the object collides with the arm; W_c large -> no collision but a pulse
# in the joint accelerations; (3.3.16) -> no collision with a smaller acceleration.
scenario: ch3-moca
kind: configuration-control
description: S3-5/S3-6 a ball crossing the elbow while the tool holds its position, fixed W_c against Colbaugh's (3.3.16) (Figures 3.17, 3.18)
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
trajectory:
  duration_s: 4                  # the ball's crossing; the tool pose held throughout
settings:
  wp: 400                        # the S3 calibration (ch3-conditioning)
  wo: 0                          # orientation free: 4 degrees of redundancy for the evasion
  kpp: 10
  kpo: 10
  wv: 1
  self_margin_mm: 50             # SCA on (rows from 50 mm): the evasion swings link 3 towards the pedestal
obstacles:
  # the thesis gives no size, SOI, path or speed (Q-13): a 60 mm ball with a 200 mm SOI (rows from a
  # 140 mm gap) crossing along +x at 0.325 m/s through the middle of link 4's upper tube (link4/2),
  # the link the held tool leaves free to swing
  - name: ball
    sphere: {center: [-500, 222, 1383], radius: 60}
    soi: 200
    path: {knots: [[0, [0, 0, 0]], [4, [1300, 0, 0]]]}
variants:
  # the thesis gives no W_c values (Q-13): 1 (collides), 100 and 1000 (clear, with the
  # acceleration pulses) against W_P = 400 (10: the ball clears, link 3 touches the pedestal)
  wc=1: {settings: {wc_mode: fixed, wc: 1}, thesis: {outcome: "W_c too small: collision"}}
  wc=100: {settings: {wc_mode: fixed, wc: 100}, thesis: {outcome: "no collision, acceleration pulse"}}
  wc=1000: {settings: {wc_mode: fixed, wc: 1000}, thesis: {outcome: "no collision, acceleration pulse"}}
  # (3.3.16) with k = 0.01 m^2 (metres: THESIS-SPEC Q-14), d_c - R_O = the gap, capped at 1e4
  colbaugh: {settings: {wc_mode: colbaugh, colbaugh_k: 0.01}, thesis: {outcome: "no collision, minimum acceleration"}}
