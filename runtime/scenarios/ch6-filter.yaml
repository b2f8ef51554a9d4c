# H6-4 (Sec. 6.3.3, Fig. 6.8): the JR3 cascade's stage (D.4: 500 / 125 / 31.25 / 7.81 Hz, each a first-
# order low-pass here, Q-46) on the Fig. 6.4 test case at f_z^d = 15 N, force axis m 5.7 / b 477, the
# contact of ch6-force-tracking (k_e 3000 N/m, mu 0.25). The thesis gives no sensor noise: uniform
# +-10 N / +-0.1 N m on every 8 kHz raw sample (noise_at: raw, before the cascade), chosen so the 125 Hz
# reading spreads by ~1 N, the size of the ripple the thesis saw (6.4.2). The thesis' verdict (7.81 Hz:
# best tracking, most noise reduction) it explains by joint flexibility coupling the sliding motion into
# the force axis; the plant here has rigid joints (Table B-5 friction only), so only the noise part can
# show (runtime.scenarios.ch6 `force_response`: spreads of the true and the measured force).
scenario: ch6-filter
description: H6-4, JR3 filter stage 125 / 31.25 / 7.81 Hz on the Fig. 6.4 test at 15 N
task: ch6-filter.pptf
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
cframe: {origin: tool, offset: [0, 0, -0.10], rpy_deg: [0, 0, 0]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 0, 1], stiffness: 3000, friction: 0.25}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
sensor: {filter: "7.81", noise_n: 10, noise_nm: 0.1, noise_at: raw}
controller: {mode: modified, kp: 400, kv: 40, lambda: 10, wv: [1, 1, 1, 1, 30, 30, 300],
             friction_compensation: false}
variants:
  f125: {sensor: {filter: "125"}}
  f31.25: {sensor: {filter: "31.25"}}
  f7.81: {sensor: {filter: "7.81"}}
measure: [force_response]
plot: force
