# H3-3 (Section 3.4.4 Case 3, Figure 3.24): three cylinders forming a triangular opening, each in a
# cylindrical SOI; the tool's trajectory is a straight line through it; then PID-tracked (Appendix D).
# Acceptance: CA off -> the trajectory is followed with link/actuator-obstacle collisions; CA on -> no
# collision.
scenario: ch3-opening
kind: configuration-control
description: H3-3 straight line through a triangular opening of three cylinders, CA off against on, PID-tracked (Figure 3.24)
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
trajectory:
  # not given (Q-25): 500 mm along (0, 1, -1)/sqrt(2) in 5 s, then 1 s held: the wrist leads the tool
  # through. Of the 26 axis and diagonal directions, the ones that keep every joint inside the robot's
  # +-170 deg (the plant's hard limits) and q2 <= 35 deg without self-contact are few (along -x, q6
  # passes 170 deg within 200 mm)
  duration_s: 5
  settle_s: 1
  move_mm: [0, 353.55, -353.55]
settings:
  wp: 400
  wo: 0                          # orientation free (the thesis names only the line), 4 DOF of redundancy
  kpp: 10
  kpo: 10
  wv: 1
  wc_mode: colbaugh
  colbaugh_k: 0.01
  self_margin_mm: 50             # SCA as in ch3-moving-sphere (rows from 50 mm, pushed back at 2 1/s)
  repulsion: 2
obstacles:
  # not given (Q-25): 30 mm bars, the sides of an equilateral triangle with a 290 mm inradius (axes) in
  # the plane through (62, 465, 894) mm (330 mm along the line from the start) normal to the line:
  # 260 mm clear around the line for the 150 mm tool sphere; SOI 130 mm (rows from a 100 mm gap)
  - name: bar0
    cylinder: {p0: [762, 260, 689], p1: [-638, 260, 689], radius: 30}
    soi: 130
  - name: bar1
    cylinder: {p0: [-539, 139, 568], p1: [161, 996, 1425], radius: 30}
    soi: 130
  - name: bar2
    cylinder: {p0: [-37, 996, 1425], p1: [663, 139, 568], radius: 30}
    soi: 130
track: true
variants:
  ca_off: {settings: {avoidance: false, self_collision: false}, thesis: {outcome: "collisions of links/actuators with the bars"}}
  ca_on: {thesis: {outcome: "no collision"}}
