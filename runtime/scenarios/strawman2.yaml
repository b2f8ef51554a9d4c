# H6-7, Strawman Task II (Sec. 6.4.3, Tables 6-5..6-7, Figs 6.17-6.21): peg in the hole, two holes,
# insertion and removal; the Chapter 6 controller (D.0): modified AHIC, kp 400, kv 40, no friction
# compensation, the 7.81 Hz JR3 stage; 1 kHz control (the rotations' b / m = 857 1/s, as ch6-misoriented).
# The peg/hole geometry is figure-only (Fig. 6.19a, Q-51); chosen here and stated:
# - peg (plexiglass) along the tool x axis, its tip at the tool point: 20 mm diameter, a 45 deg cone head
#   from 3 mm radius over 7 mm, 40 mm to a 25 mm-radius flange;
# - holes: 10.25 mm bore radius (0.25 mm radial clearance, Sec. 6.5; 0.5 mm diametral, Ch. 7), 50 mm
#   deep under a 45 deg chamfer of outer radius 18.5 mm (hole 1) and 15 mm (hole 2): the tip ring's
#   edge still lands on the chamfer from 15 mm (hole 1) and 11.5 mm (hole 2) off the axis, the
#   positioning accuracy Fig. 6.19b says suffices;
# - contacts: 10^4 N/m each (the conservative k_e of 6.3.14 the Table 6-7 force impedances were made
#   for: zeta ~1), 20 N s/m, plexiglass on plexiglass mu 0.3; the flange seats on the block's top;
# - the block not calibrated (D.7): it sits 2 mm (x) and 5 mm (y) off and 1 deg about z from where the
#   task file puts the holes (hole 1 planned at (0, 0), hole 2 at (0, 0.08) in {C}), so the peg must
#   correct ~5 mm laterally (the thesis: ~5 mm in y at hole 1).
# Hole 2 lies along y from hole 1: a transfer along +x at this configuration stalls 10.6 mm short of
# its target (joint 1's Coulomb friction, 19.2 N m, is more than the ERC's 10 mm error commands; no
# friction compensation), beyond hole 2's 11.5 mm capture (measured; the thesis' layout is unknown).
# runtime.scenarios.ch6 `holes`: summary.json's holes (the first variant's also at the top level).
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
variants:
  nominal: {}
  misoriented-holes:                   # the thesis' variant: ~5 deg error on the holes' axes
    environment: {peg_in_hole: {block: {rpy_deg: [5, 0, 1]}}}
measure: [holes]
plot: force
