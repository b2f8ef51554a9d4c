# H3-1 (Section 3.4.4 Case 1, Figures 3.20, 3.22): the tool commanded from its initial to a final
# position with the orientation sub-task off, two static spheres; the joint trajectory of the kinematic
# simulation is then tracked by independent joint PID at 200 Hz on the simulated arm with friction
# (runtime.tracking.track, Appendix D). Acceptance: CA off -> position tracked but several collisions;
# CA on -> no collision; joint 1's set point leads the measured joint by ~0.1 s; final errors by stiction.
scenario: ch3-static-spheres
kind: configuration-control
description: H3-1 tool to a final position past two static spheres, CA off against on, PID-tracked (Figures 3.20, 3.22)
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
trajectory:
  # the thesis gives no trajectory (Q-25): the A.2 final position in 5 s, then 1 s held
  duration_s: 5
  settle_s: 1
  position_mm: [500, 500, 1102.3]
settings:
  wp: 400
  wo: 0                          # "orientation sub-task off"
  kpp: 10
  kpo: 10
  wv: 1
  wc_mode: colbaugh              # the time-varying W_c (3.3.16) the thesis proposes after S3-5/S3-6
  colbaugh_k: 0.01
obstacles:
  # sizes and places not given (Q-25): two balls on the sweep of the elbow (link 4's actuator and
  # upper tube) and of the forearm (link 5's tube) along the CA-off run, each about 55 mm deep into it
  - name: ball_a
    sphere: {center: [250, 320, 1580], radius: 80}
    soi: 200
  - name: ball_b
    sphere: {center: [330, 470, 1360], radius: 70}
    soi: 190
track: true
variants:
  ca_off: {settings: {avoidance: false, self_collision: false}, thesis: {outcome: "several collisions"}}
  ca_on: {thesis: {outcome: "no collision", pid_lag_s: 0.1}}
