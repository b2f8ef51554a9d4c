# Force control and collision avoidance together (issue 9; THESIS-SPEC A.7): the Table 5-3 force task
# (5.4.3: free motion to the surface in 3 s, then 60, 80, 40, 0 N along z_C) by the modified AHIC while
# a sphere comes at REDIESTRO's elbow. The active collision rows of ca_rows (level 1: 3.3.15 with the
# A.7 bias) are additional tasks of the RR (5.2.4), so the arm's one degree of redundancy (the self-
# motion, mostly the elbow's swivel) takes the elbow out of the sphere's way and the tool keeps the
# force. The thesis does this only on the planar arm (Chapter 4); on REDIESTRO every number below is
# our choice:
# - the sphere (radius 50 mm, SOI 150 mm: its rows act while a gap is < 100 mm) moves along the self-
#   motion's direction at the elbow, (-0.288, 0.815, 0.503) (the elbow point's velocity for the null
#   vector of the 6 x 7 Jacobian at the configuration of t = 3.5 s): from 0.40 m back along it (gap
#   ~290 mm) at 0.5 s to 0.06 m (centre inside the joint-5 actuator's 60 mm radius: a 53 mm overlap
#   without avoidance) at 2.5 s, then holds, pressing on the elbow through every contact segment.
#   Coming from the other side it pushes the elbow along the self-motion towards the base (link3
#   meets the pedestal, the self rows then fight the evasion: the forces miss by up to 4 N); arriving
#   during contact (3.5-7.5 s) it moves the arm while the force is held and, with Table B-5 stiction
#   and no friction compensation, the 80 N segment averages 74.1 N (ca_off 83.6 N).
# - W_c fixed 1000 (the order of the main task's W_P = 1000), kv_ca 20 1/s (the ERC's Kv), repulsion
#   1 1/s (the gap rate is driven to repulsion (margin - gap): without it the rows only stop the
#   approach, and the ball still overlaps by 28 mm); self-collision rows on with a 10 mm margin (the
#   tool sphere is 15 mm from link 5's forearm cylinder at this configuration, a built-in gap).
# - the rest as table5-3.yaml, so ca_off (gaps measured, no rows) is the Table 5-3 run bit for bit.
# Variants: ca_off, ca_on. Lengths in m (this file's unit), times in s.
scenario: force-avoidance
description: Table 5-3 force task with a sphere moving into the elbow, collision rows off/on in the RR
task: table5-3.pptf
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}   # isotropic configuration (Table B-1)
cframe: {origin: tool, offset: [0, 0, -0.05], rpy_deg: [180, 0, 0]}  # surface 5 cm below the tool, z_C down
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 0, -1], stiffness: 10000}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
sensor: {filter: "125"}
controller: {kp: 100, kv: 20, lambda: 10, wv: [1, 1, 1, 1, 30, 30, 300], friction_compensation: false}
obstacles:
  - name: ball
    sphere: {center: [0.0173, 0.1031, 1.4488], radius: 0.05}      # elbow - 0.06 m along the self-motion
    soi: 0.15
    path: {knots: [[0.5, [0.0979, -0.2771, -0.1710]], [2.5, [0, 0, 0]]]}  # from -0.40 m along it
avoidance: {wc_mode: fixed, wc: 1000, kv_ca: 20, repulsion: 1.0, self_collision: true, self_margin: 0.01}
variants:
  ca_off: {avoidance: {avoidance: false, self_collision: false}}   # the gaps measured, no rows
  ca_on: {}
plot: force
