# 3R planar arm of the thesis (../shared/000_315b4bc198a0bd4a.txt), Section 2.4.1.5 (joint-limit
# avoidance simulations) and Section 4.3.2.3 / Figure 4.6 (AHIC simulations).
#
# FROM THE THESIS (Section 2.4.1.5): link lengths 0.75 m, 0.75 m, 0.5 m; joint limits
# q_min = [-90, -60, -75] deg, q_max = [45, 75, 45] deg. Nothing else about this arm is given.
#
# NOT FROM THE THESIS: the thesis gives no inertial data, no gravity direction and no actuator data
# for this arm. Everything below marked "chosen" is our choice:
#  * Plane of motion (chosen): VERTICAL. The joint axes z_i are horizontal, the arm moves in the x-y
#    plane of the base frame {0} with y0 pointing up, so gravity lies in the plane of motion and the
#    gravity vector G(q) is nonzero (at q = 0 the arm is stretched out horizontally along x0, the
#    configuration of largest gravity load). We chose vertical so that gravity is exercised.
#  * Links (chosen): uniform solid aluminium bars, density rho = 2700 kg/m^3, square cross-section
#    b x h = 0.05 m x 0.05 m (b along y_i, in the plane of motion; h along z_i, the joint axis),
#    length L_i = a_i = the link length above. Hence, for each link i:
#      mass  m   = rho * L * b * h           = 6.75 * L kg
#      com       = [L/2, 0, 0]               (mid-link, frame {i}; x_i points along the link)
#      Ixx       = m (b^2 + h^2) / 12        (about the bar's long axis)
#      Iyy       = m (L^2 + h^2) / 12
#      Izz       = m (L^2 + b^2) / 12        (about an axis parallel to the joint axis)
#      products  = 0                          (x_i, y_i, z_i are principal axes of the bar)
#    All principal moments are > 0 and satisfy the triangle inequality (Ixx + Iyy >= Izz etc.).
#    Values (exact decimals):  L = 0.75: m = 5.0625, Ixx = 0.002109375, Iyy = Izz = 0.238359375
#                              L = 0.5 : m = 3.375,  Ixx = 0.00140625,  Iyy = Izz = 0.071015625
#  * No motors, friction, velocity limits, interface or sensor data (none given): omitted.
name: planar3
description: 3R planar arm of thesis Sections 2.4.1.5 and 4.3.2.3 (vertical plane; inertial data chosen, not from the thesis)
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
    limits: {lower: -90, upper: 45}
    mass: 5.0625
    com: [0.375, 0, 0]
    inertia: {xx: 0.002109375, yy: 0.238359375, zz: 0.238359375, xy: 0, yz: 0, zx: 0}
  - name: link2
    joint: revolute
    dh: {alpha: 0, a: 0.75, d: 0, theta: 0}
    limits: {lower: -60, upper: 75}
    mass: 5.0625
    com: [0.375, 0, 0]
    inertia: {xx: 0.002109375, yy: 0.238359375, zz: 0.238359375, xy: 0, yz: 0, zx: 0}
  - name: link3
    joint: revolute
    dh: {alpha: 0, a: 0.75, d: 0, theta: 0}
    limits: {lower: -75, upper: 45}
    mass: 3.375
    com: [0.25, 0, 0]
    inertia: {xx: 0.00140625, yy: 0.071015625, zz: 0.071015625, xy: 0, yz: 0, zx: 0}
# Collision model (chosen; the thesis' links are line segments and its obstacles circles, Sec. 2.4.2):
# each link a capsule along its x axis from its joint to the next one (the tool point for link 3) of
# radius 25 mm = half the 50 mm bar of the inertial data above, so an obstacle sphere centred in the
# plane of motion (z = 0) first touches the capsule where it would touch the bar's side face. The
# capsules' round ends reach 25 mm past each joint (the bar's square ends do not: a slight
# over-approximation at the joints). Self-collision: links 1 and 3 (the adjacent links are excluded).
collision:
  links:
    link1: [{capsule: {p0: [0, 0, 0], p1: [0.75, 0, 0], radius: 0.025}}]
    link2: [{capsule: {p0: [0, 0, 0], p1: [0.75, 0, 0], radius: 0.025}}]
    link3: [{capsule: {p0: [0, 0, 0], p1: [0.5, 0, 0], radius: 0.025}}]
