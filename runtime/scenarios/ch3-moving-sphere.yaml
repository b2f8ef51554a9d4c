# H3-2 (Section 3.4.4 Case 2, Figures 3.21, 3.23): the tool holds its position while its orientation
# changes (a 6-DOF main task: 1 degree of redundancy), a moving sphere; MOCA, JLA with joint 2's +35 deg
# software limit and SCA; then PID-tracked (Appendix D). Acceptance: without provisions collisions with
# the object (and, in the thesis, with the base); with them none. The thesis' joint 2 reverses at 0.9 s,
# is at ~30 deg at 2 s and reverses again at 2.4 s at the +35 deg limit (summary.json: q2_reversals_s,
# q2_deg_at_2_s).
scenario: ch3-moving-sphere
kind: configuration-control
description: H3-2 tool position held while it turns 55 deg, a ball crossing, MOCA + JLA (q2 <= 35 deg) + SCA, PID-tracked (Figures 3.21, 3.23)
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
trajectory:
  # the thesis gives no orientation change (Q-25): 55 deg about the base y axis in 4 s, held 1 s. It
  # drives joint 2 up (towards the base). Faster or larger turns (65 deg in 3 s) hold joint 2 at its
  # +35 deg limit while the ball passes; the PID-tracked arm, which has no gravity compensation
  # (Appendix D), then sags 5 deg past the set point into the plant's stop
  duration_s: 4
  settle_s: 1
  rotate: {axis: [0, 1, 0], angle_deg: 55}
settings:
  wp: 400
  wo: 400
  kpp: 10
  kpo: 10
  wv: 1
  wc_mode: colbaugh
  colbaugh_k: 0.01
  # REDIESTRO's limits: the robot file's q2 <= +35 deg software limit (Section 3.4.4), +-170 deg
  # elsewhere; buffer 5 deg, W_0 1000
  jla_buffer_deg: 5
  jla_w0: 1000
  # SCA rows from 50 mm, pushed back at 2 1/s: the thesis' "inhibit approach" alone (repulsion 0)
  # lets link 3's body sink into the pedestal while the ball is avoided with one degree of redundancy
  self_margin_mm: 50
  repulsion: 2
obstacles:
  # not given (Q-25): a 70 mm ball with a 300 mm SOI crossing along -y at 0.4 m/s past link 4's upper
  # tube. The thesis' moving object was virtual (Sec. 3.4.2: seen in MRS only): the PID-tracked arm,
  # lagging its set points, does touch this one (summary.json: tracked_min_distance_m)
  - name: ball
    sphere: {center: [350, 900, 1400], radius: 70}
    soi: 300
    path: {knots: [[0, [0, 0, 0]], [3, [0, -1200, 0]]]}
track: true
watch: {joint: 2, at_s: 2.0}
variants:
  ca_off: {settings: {avoidance: false, self_collision: false, jla: false},
           thesis: {outcome: "collisions with the object and self-collision with the base"}}
  ca_on: {settings: {jla: true},
          thesis: {outcome: "no collision", q2_reversals_s: [0.9, 2.4], q2_deg_at_2_s: 30}}
