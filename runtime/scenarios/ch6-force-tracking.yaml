# H6-2 / H6-3 (Sec. 6.3.1.3, Figs 6.5, 6.6): the force response on the Fig. 6.4 test case with the force
# axis m 1600 / b 8000 (the design for k_e = 10^4 N/m: omega_n 2.5 rad/s, "2.53 s expected") against the
# retuned m 400 / b 4000. The thesis measured ~10 s and ~5 s: the real contact is much softer. The
# contact here is chosen to reproduce that: k_e = 3000 N/m (eraser pad + board + harmonic drives + links,
# D.3): the loop (6.3.3) is then overdamped, zeta = b / (2 sqrt(k_e m)) = 1.83 for both (6.3.16 keeps
# zeta), its slow pole (~k_e / b) gives 2 % settling of 9.6 s and 4.8 s from contact at the approach
# speeds F^d / b (the ideal loop; runtime.scenarios.ch6 `force_response`, which also gives the
# k_e = 10^4 prediction, 2.1 s by the same 2 % definition: the thesis' 2.53 s is T_n = 2 pi / omega_n).
# Surface friction mu 0.25 (5 N at 20 N).
# The Chapter 6 controller (D.0): modified AHIC, kp 400, kv 40, no friction compensation, 7.81 Hz JR3.
scenario: ch6-force-tracking
description: H6-2/H6-3, 20 N force response, force axis m 1600 / b 8000 against m 400 / b 4000 (k_e 3000 N/m)
task: ch6-force-tracking-m1600.pptf
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
cframe: {origin: tool, offset: [0, 0, -0.10], rpy_deg: [0, 0, 0]}   # board 10 cm below the tool, z_C up
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 0, 1], stiffness: 3000, friction: 0.25}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
sensor: {filter: "7.81"}
controller: {mode: modified, kp: 400, kv: 40, lambda: 10, wv: [1, 1, 1, 1, 30, 30, 300],
             friction_compensation: false}
variants:
  m1600-b8000: {}
  m400-b4000: {task: ch6-force-tracking-m400.pptf}
measure: [force_response]
plot: force
