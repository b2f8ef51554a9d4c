# E2-1..E2-5 (thesis Sec. 2.4.1, Figures 2.7-2.9; THESIS-SPEC B.1-B.4): joint-limit avoidance on the
# 3R planar arm (robots/planar3.yaml: l = 0.75, 0.75, 0.5 m; q_min = -90, -60, -75 deg, q_max = 45,
# 75, 45 deg), velocity-level configuration control (2.3.19) of the 2-D tip position (W_P = diag(W_e,
# W_e, 0), W_O = 0: m = 2, n = 3, r = 1), 10 ms Euler steps.
#   none        no joint-limit avoidance (E2-1: q3 passes its minimum, -75 deg)
#   inequality  approach I (2.4.2-2.4.4): J_c = e_i, Z^d = q_m, the cosine buffer weight; the thesis'
#               nominal W_0 = 100, W_v = 5, W_e = 10, tau = 5 deg (E2-2)
#   opt-p2/4/6  approach II (2.3.22-2.3.28, 2.4.7): minimise psi = sum |x_i|^p, x = (q - q_c) / dq,
#               q_c = mid-range, dq = range, as the additional task Z = N_e^T dpsi/dq, Z^d = 0
#               (E2-3, E2-4; p = 6 "gave good results", Sec. 2.4.1.4)
# Chosen (the thesis' trajectory is in Figure 2.6 only, Q-26; its reference gain, and W_c, K_z of
# approach II, are not given, Q-27):
#  * the start q0 = (0, -30, -65) deg (tip at (1.356, -0.873) m; q3 10 deg from its minimum) and a
#    straight line of the tip to (1.2, -0.6) m in 5 s, then 1 s held: a move up and inward that the
#    minimum-norm solution makes largely by folding the wrist (q3), so that without JLA q3 passes
#    -75 deg (E2-1), while q1 and q2 can take the motion over within their limits (approach I then
#    tracks with q3 at its limit);
#  * the closed-loop reference Pdot_r = Pdot^d + K_pp (P^d - P), K_pp = 10 1/s (Ch. 3's value);
#  * JLA's velocity target Zdot_r = K_c (q_m - q), K_c = 10 1/s = K_pp;
#  * approach II: W_c = 10 (= W_e: the same priority as the main task) and Zdot_r = -K_z Z with
#    K_z = 10 1/s (= K_pp); the same W_e, W_v as approach I. Measured sensitivity (joint margins,
#    deg): with W_c = 30 or 100, p = 4 and p = 6 both follow psi's minimum on the self-motion manifold
#    and end alike (21.6, 3.4, 4.9), p = 2 1.0 deg from q3's limit; with W_c = 3, p = 2 and p = 6 let
#    q3 1.6 and 1.4 deg past its limit (the row too weak against W_v = 5), p = 4 keeps 3.8 deg.
# Acceptance (tests/test_ch2.py): none q3 < -75 deg; inequality and opt-* no violation beyond the
# least-squares compromise of a finite W_0 (inequality settles 0.1 deg past q3's limit: the row Z^d =
# q_m at W_0 / 2 = 50 against the main task, stated, not hidden); opt-p2 enters the 5 deg buffer; the
# minimum margins of p = 4, 6 exceed p = 2's; the tip tracked in every variant.
scenario: ch2-jla
kind: configuration-control
robot: planar3
description: E2-1..E2-5 planar joint-limit avoidance without, by inequality (approach I) and by optimisation p = 2, 4, 6 (approach II)
initial: {q_deg: [0, -30, -65]}
trajectory:
  duration_s: 5
  settle_s: 1
  position_mm: [1200, -600, 0]
settings:
  wp: [10, 10, 0]
  wo: 0
  wv: 5
  kpp: 10
  avoidance: false
  self_collision: false          # links 1 and 3 never come near on this path (their gaps still measured)
  jla_buffer_deg: 5
  jla_w0: 100
  jla_kc: 10
  opt_w: 10
  opt_kz: 10
variants:
  none: {settings: {jla: false}, thesis: {figure: 2.7a, q3: "violates its minimum (-75 deg)"}}
  inequality: {settings: {jla: true}, thesis: {figure: 2.7b, q3: "does not violate its limit; trajectory followed"}}
  opt-p2: {settings: {opt: jla-p, opt_p: 2}, thesis: {figure: 2.8a, q3: "enters the buffer (-75 .. -70 deg) without violating"}}
  opt-p4: {settings: {opt: jla-p, opt_p: 4}, thesis: {figure: 2.8b, joints: "all stay far from their limits; p = 4 keeps q3 furthest (Fig 2.9)"}}
  opt-p6: {settings: {opt: jla-p, opt_p: 6}, thesis: {text: "p = 6 gave good results (Sec. 2.4.1.4)"}}
