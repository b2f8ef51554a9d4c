# H6-6, Strawman Task I (Sec. 6.4.2, Table 6-4, Figs 6.12-6.16): surface cleaning with the eraser pad on
# the white-board; the Chapter 6 controller (D.0): modified AHIC, kp 400, kv 40, no joint-friction
# compensation, the 7.81 Hz JR3 stage, the full plant (Table B-5 friction, DAC, encoders).
# The contact: k_e 3000 N/m (ch6-force-tracking: the stiffness that reproduces the ~10 s / ~5 s force
# responses of Figs 6.5, 6.6) and Coulomb friction mu = sqrt(2^2 + 5^2) / 20 = 0.269, the thesis' 2 N (x)
# and 5 N (y) at 20 N along the strokes' direction (2, 5). The eraser's universal joint: a point contact
# (no moment); v_reg 1 mm/s: Coulomb friction at 99.6 % of mu f_n at the strokes' 12 mm/s peak speed.
# runtime.scenarios.ch6 `strawman1`: the force over the thesis' 15-80 s window, segment 2's
# static error, the position errors and friction of the sliding segments.
scenario: strawman1
description: H6-6, Strawman Task I (surface cleaning, Table 6-4) with surface friction, 20 N on the board
task: strawman1.pptf
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
cframe: {origin: tool, offset: [0, 0, -0.10], rpy_deg: [0, 0, 0]}   # board 10 cm below the tool, z_C up
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 0, 1], stiffness: 3000, friction: 0.269, v_reg: 0.001}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
sensor: {filter: "7.81"}
controller: {mode: modified, kp: 400, kv: 40, lambda: 10, wv: [1, 1, 1, 1, 30, 30, 300],
             friction_compensation: false}
measure: [strawman1, errors]
plot: surface
