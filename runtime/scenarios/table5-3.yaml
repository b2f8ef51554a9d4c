# Scenario 1 (5.4.3, Table 5-3, Figure 5.24): free motion to the surface in 3 s, then 60, 80, 40 and
# 0 N along z; original AHIC (Figure 5.1: no ERC, lambda = 0) against the modified AHIC
# (Figure 5.22: online target trajectory + ERC, Kp = 100, Kv = 20, lambda = 10); no friction
# compensation, full plant (friction, DAC, encoders, JR3 filter).
scenario: table5-3
description: Table 5-3 five-segment z-axis force task, original vs modified AHIC (Figure 5.24)
task: table5-3.pptf
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}   # isotropic configuration (Table B-1)
cframe: {origin: tool, offset: [0, 0, -0.05], rpy_deg: [180, 0, 0]}  # surface 5 cm below the tool, z_C down
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 0, -1], stiffness: 10000}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
# JR3 second stage (125 Hz): a noise-free simulation does not need the 7.81 Hz stage chosen on the
# hardware (6.3.3), whose 20 ms lag in the J^T F feed-forward would dominate the force transients.
sensor: {filter: "125"}
# Wv penalises the wrist joints (small inertia, comparatively large friction, Table B-5) so the RR
# moves the heavy joints, which break away at a much lower Cartesian acceleration.
controller: {kp: 100, kv: 20, lambda: 10, wv: [1, 1, 1, 1, 30, 30, 300], friction_compensation: false}
variants:
  original: {controller: {mode: original, lambda: 0}}     # Figure 5.1: no ERC, no velocity damping
  modified: {controller: {mode: modified}}
plot: force
