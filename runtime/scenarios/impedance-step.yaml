# Scenario 3 (5.3, Figures 5.4-5.8): the integration test of the AHIC. Kinematic simulation (the arm
# and the inverse dynamics replaced by double integrators, Figure 5.4) with the surface spring; the
# response must match the ideal 1-DOF impedance of each axis (Figure 5.6), computed by runtime/ideal.py.
scenario: impedance-step
description: 1 N step force on the position-controlled axes and 20 N force step, against the ideal impedance
task: impedance-step.pptf
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
cframe: {origin: tool, rpy_deg: [180, 0, 0]}           # z_C points down, into the surface
environment:
  surface: {frame: C, point: [0, 0, 0.005], normal: [0, 0, -1], stiffness: 11000}
  external_force: {start_s: 0.5, end_s: 4.0, force: [1, 1, 1]}   # on the tool, {C} axes [N]
plant: {model: kinematic, encoders: false}
sensor: {filter: none, adc: false}                    # ideal sensor, as in the Simulink kinematic simulation
controller: {mode: modified, kp: 100, kv: 20, lambda: 10}
ideal: true
plot: impedance
