# S4-8 (thesis Figure 4.19; THESIS-SPEC C.6, C.5 (4.3.20-4.3.22)): ch4-adaptive.yaml's task-on run
# with the measured force = actual + uniform noise in (-15 N, 15 N), independent per axis and per
# controller sample (1 kHz; Q-39: the thesis says neither). The force error grows markedly, the
# position error stays practically unchanged; V-dot <= -k_D |s|^2 + delta |s| with delta ~ |J| 15 N:
# s settles in a residual set of size ~ delta / k_D, and the estimates stay bounded (projection).
# Variants: exact_force (= ch4-adaptive task_on) and noise (+-15 N); everything else as ch4-adaptive.yaml,
# whose header states the choices.
scenario: ch4-adaptive-noise
description: S4-8 adaptive AHIC (C.5) as ch4-adaptive with +-15 N uniform noise on the measured force
robot: robots/planar3_ch4.yaml
task: ch4-hold.pptf
duration_s: 5
initial: {q_deg: [89.3881801, -47.5734825, -71.81469759]}
cframe: {origin: [1, 1, 0], rpy_deg: [0, 0, 90]}
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 1, 0], stiffness: 10000}
plant: {model: dynamic, rate_hz: 4000, friction: false, actuators: false, encoders: false}
sensor: {filter: none, adc: false, noise_n: 15}
controller: {mode: slotine-li, rate_hz: 1000, wp: [1000, 1000, 0], wo: 0, wv: 1, lambda_x: 10, kd: 50,
             gamma: 5, theta: {mass_scale: 1.3, first_moment_scale: 1.3}, projection: {relative: 2, absolute: 0.5}}
avoidance: {wp: [1, 1, 0], wo: [0, 0, 0], self_collision: false, angle_c: [0, 0, 1], angle: -1.4835298641951802,
            angle_w: 1000, angle_k: 10}
variants:
  exact_force: {sensor: {noise_n: 0}}
  noise: {}
plot: force
measure: [joints, errors, adaptive]
