scenario: strawman2
description: H6-7, Strawman Task II (peg in the hole, Tables 6-5..6-7), two holes, insertion and removal
task: strawman2.pptf
initial: {q_deg: [-27.24, -65.53, 127.41, 60.38, -1.39, 124.48, -76.25]}   # ch6-misoriented's: tool x down
cframe: {origin: tool, offset: [0, 0, -0.15], rpy_deg: [0, 0, 0]}
environment:
  peg_in_hole:
    block: {origin: [0.002, 0.005, 0], rpy_deg: [0, 0, 1], stiffness: 10000, damping: 20, friction: 0.3}
    bore_radius: 0.01025
    depth: 0.05
    holes: [{name: hole1, center: [0, 0], chamfer_radius: 0.0185},
            {name: hole2, center: [0, 0.08], chamfer_radius: 0.015}]
    peg: {radius: 0.010, tip_radius: 0.003, cone_length: 0.007, length: 0.040, flange_radius: 0.025}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
sensor: {filter: "7.81"}
controller: {mode: modified, rate_hz: 1000, kp: 400, kv: 40, lambda: 10, wv: [1, 1, 1, 1, 30, 30, 300],
             friction_compensation: false}
measure: [holes]
plot: force
