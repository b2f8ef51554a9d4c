# H6-1 (Sec. 6.3.1.2, Fig. 6.3): a 13 cm step on an impedance-controlled axis, m 112, b 700, k 1100
# (zeta 0.997, T_n 2.0 s), against the ideal mass-spring-damper (runtime.scenarios.ch6 `step`: D.2's
# e = 130 mm -> 69.5 mm at 0.5 s, 23.2 at 1 s, 13 at 1.24 s, 2.6 at 1.86 s, 0.1 at 3 s).
# The Chapter 6 controller (D.0): modified AHIC, ERC kp 400, kv 40, no friction compensation, the
# 7.81 Hz JR3 stage, the full plant (Table B-5 friction, DAC, encoders). {C}: the base axes at the
# initial tool point (z_C up); no surface: the step is in free space.
scenario: ch6-impedance-step
description: H6-1, 13 cm z step under impedance control (m 112, b 700, k 1100) against the ideal response
task: ch6-impedance-step.pptf
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
cframe: {origin: tool, rpy_deg: [0, 0, 0]}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
sensor: {filter: "7.81"}
controller: {mode: modified, kp: 400, kv: 40, lambda: 10, wv: [1, 1, 1, 1, 30, 30, 300],
             friction_compensation: false}
measure: [step, errors]
plot: force
