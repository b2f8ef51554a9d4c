# The 3R planar arm of the Chapter 4 simulations (thesis Section 4.3.2.3, Figure 4.6; THESIS-SPEC C.3):
# robots/planar3.yaml (the Chapter 2 arm: l = 0.75/0.75/0.5 m, the same chosen aluminium-bar inertia,
# vertical plane, gravity -y0) with the joint limits of Chapter 4 and collision capsules of radius
# 50 mm (the bars' full 50 mm width; the Chapter 4 obstacle set-ups are placed for these).
# Chapter 4 gives no limits except q3,min = -80 deg for JLA in S4-1, and its S4-1 run without JLA
# takes q3 below -100 deg (THESIS-SPEC C.6), past the Chapter 2 limit of -75 deg, so the Chapter 2
# limits cannot be the plant's hard limits here. Chosen: q3 in [-120, 120] deg (hard limits of the
# simulated plant; the scenarios' JLA margin of 40 deg puts q3's JLA limit at -80 deg), q1 and q2 in
# [-180, 180] deg (nothing in Chapter 4 limits them; finite, as the collision rows' checks need).
name: planar3_ch4
description: 3R planar arm of thesis Section 4.3.2.3 (Chapter 4 limits; vertical plane; inertial data chosen, not from the thesis)
source: "Thesis Section 2.4.1.5 (lengths, limits); inertial data: uniform aluminium bars, our choice"
# Craig's modified DH: alpha_{i-1} = 0 everywhere, a_{i-1} = length of the previous link.
convention: modified
# length: dh, tool.position, prismatic limits; angle: dh, tool.rpy, revolute limits; mass, com, inertia:
# the link data; motor, interface and sensor data are SI.
units: {length: m, angle: deg, mass: kg, com: m, inertia: kg m^2}
# Base frame {0}: z0 = joint-1 axis (horizontal), y0 up, so gravity is -y0 (vertical plane, chosen).
gravity: [0, -9.81, 0]
inertia_convention: tensor           # all products are zero, so the convention does not matter
# Tool frame at the tip of link 3: TransX(0.5 m) after frame {3}.
tool: {position: [0.5, 0, 0], rpy: [0, 0, 0]}
links:
  - name: link1
    joint: revolute
    dh: {alpha: 0, a: 0, d: 0, theta: 0}
    limits: {lower: -180, upper: 180}
    mass: 5.0625
    com: [0.375, 0, 0]
    inertia: {xx: 0.002109375, yy: 0.238359375, zz: 0.238359375, xy: 0, yz: 0, zx: 0}
  - name: link2
    joint: revolute
    dh: {alpha: 0, a: 0.75, d: 0, theta: 0}
    limits: {lower: -180, upper: 180}
    mass: 5.0625
    com: [0.375, 0, 0]
    inertia: {xx: 0.002109375, yy: 0.238359375, zz: 0.238359375, xy: 0, yz: 0, zx: 0}
  - name: link3
    joint: revolute
    dh: {alpha: 0, a: 0.75, d: 0, theta: 0}
    limits: {lower: -120, upper: 120}
    mass: 3.375
    com: [0.25, 0, 0]
    inertia: {xx: 0.00140625, yy: 0.071015625, zz: 0.071015625, xy: 0, yz: 0, zx: 0}
# Collision model: each link a capsule of radius 50 mm along its x axis from its joint to the next one
# (the tool point for link 3), the planar arm's links of Chapters 2 and 4 (obstacles there are spheres
# in the plane; the thesis gives no link width, so 50 mm is our choice). Self-collision: links 1 and 3.
collision:
  links:
    link1: [{capsule: {p0: [0, 0, 0], p1: [0.75, 0, 0], radius: 0.05}}]
    link2: [{capsule: {p0: [0, 0, 0], p1: [0.75, 0, 0], radius: 0.05}}]
    link3: [{capsule: {p0: [0, 0, 0], p1: [0.5, 0, 0], radius: 0.05}}]
