# Scenario 2 (5.4.2.1, Figures 5.13-5.15): kinematic instability of redundancy resolution at the
# acceleration level. The arm is replaced by double integrators (perfect inverse dynamics, Figure
# 5.12) and starts with a non-zero joint velocity; the tool goes to a pose near the edge of the
# workspace in 3 s and holds it. Without velocity damping (lambda = 0) the self-motion is not
# controlled; lambda = 5, 10, 50 damp it (5.4.3), lambda = 10 being the thesis' choice.
scenario: self-motion
description: self-motion with non-zero initial joint velocity, RR velocity damping lambda = 0, 5, 10, 50
task:
  angles: deg
  segments:
    # all axes position-controlled with the free-motion impedance of Table 5-1
    - T: 3
      position: [0.30, 0.15, -0.20]            # m in {C} (= base axes at the initial tool point)
      orientation: [y, y, y]                    # keep the initial orientation
      S: "111111"
      M: [1, 1, 1, 1, 1, 1]
      B: [20, 20, 20, 20, 20, 20]
      K: [100, 100, 100, 100, 100, 100]
duration_s: 7                                   # before any joint reaches its JLA buffer
initial:
  q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]
  qd: [0.3, -0.3, 0.3, 0.3, -0.3, 0.3, 0.3]     # rad/s
cframe: {origin: tool}
plant: {model: kinematic, encoders: false}
sensor: {filter: none}
controller: {mode: modified, kp: 100, kv: 20}
variants:
  lambda=0: {controller: {lambda: 0}}
  lambda=5: {controller: {lambda: 5}}
  lambda=10: {controller: {lambda: 10}}
  lambda=50: {controller: {lambda: 50}}
plot: self-motion
