# REDIESTRO: REdundant, Dextrous, Isotropically Enhanced, Seven Turning-pair RObot (McGill CIM).
# Every number below is copied from Appendix B of the thesis (../shared/000_315b4bc198a0bd4a.txt)
# as printed; units are stated per block.
name: rediestro
description: 7R redundant arm of the thesis, Appendix B (Tables B-1 to B-6)
source: "Thesis Appendix B, Tables B-1..B-6"
# Table B-1 lists alpha_{i-1}, a_{i-1}, b_i (= d_i), q_i: Craig's modified DH.
convention: modified
# length: dh, tool.position, prismatic limits; angle: dh, tool.rpy, revolute limits; mass, com, inertia:
# the link data; motor, interface and sensor data are SI.
units: {length: mm, angle: deg, mass: kg, com: m, inertia: kg m^2}
gravity: [0, 0, -9.81]               # m/s^2 in the base frame {R1}; z1 points up (d1 = 952.29 mm)
# Table B-4 footnote: the tensor about the CoM is [[Ixx,-Ixy,-Izx],[-Ixy,Iyy,-Iyz],[-Izx,-Iyz,Izz]]
# (the footnote prints -Izz on the diagonal: a typo, Izz is a principal-axis moment and must be +).
inertia_convention: products
# Table B-1 last row: the tool frame {T} = {8} is TransX(234.44 mm) after frame {7}.
tool: {position: [234.44, 0, 0], rpy: [0, 0, 0]}
# Joint limits: the thesis gives only the +35 deg software limit of joint 2 (Section 3.4.4, prevents
# self-collision with the base). The other limits are our choice, +-170 deg, which contains the
# isotropic configuration of Table B-1 (q6 = 150.25 deg) and leaves room for cable wrap.
# Link data: mass Table B-2 (kg), com Table B-3 (m, frame {i}), inertia Table B-4 (kg m^2, about the
# CoM, axes of {i}), motor Table B-5 (all referred to the output shaft).
links:
  - name: link1
    joint: revolute
    dh: {alpha: 0.0, a: 0.0, d: 952.29, theta: 0}
    limits: {lower: -170, upper: 170}
    mass: 17.313
    com: [0.00048, -0.1607, -0.1186]
    inertia: {xx: 0.89926, yy: 0.31342, zz: 0.62745, xy: -2.7e-5, yz: 0.3689, zx: -1.2e-5}
    motor: {encoder_ppr: 200, quadrature: 4, gear_ratio: 200, torque_constant: 40, max_current: 4.9,
            rotor_inertia: 10.1, coulomb: 19.2, stiction: 15.36, viscous: 0.14}
  - name: link2
    joint: revolute
    dh: {alpha: -58.31, a: 0.0, d: -22.91, theta: 0}
    limits: {lower: -170, upper: 35}
    mass: 5.580
    com: [0.1155, -0.0036, -0.0389]
    inertia: {xx: 0.02573, yy: 0.13223, zz: 0.11099, xy: -0.0045, yz: 0.0012, zx: -0.0404}
    motor: {encoder_ppr: 360, quadrature: 4, gear_ratio: 260, torque_constant: 55, max_current: 8.1,
            rotor_inertia: 57.4, coulomb: 47.3, stiction: 25.84, viscous: 0.34}
  - name: link3
    joint: revolute
    dh: {alpha: -20.0289, a: 231.13, d: 36.93, theta: 0}
    limits: {lower: -170, upper: 170}
    mass: 28.586
    com: [-0.0011, -0.1176, -0.1539]
    inertia: {xx: 1.6620, yy: 0.7860, zz: 0.9387, xy: 0.0001, yz: 0.1221, zx: 0.0003}
    motor: {encoder_ppr: 360, quadrature: 4, gear_ratio: 260, torque_constant: 55, max_current: 8.1,
            rotor_inertia: 57.4, coulomb: 47.3, stiction: 25.84, viscous: 0.34}
  - name: link4
    joint: revolute
    dh: {alpha: 105.26, a: 0.0, d: 0.0, theta: 0}
    limits: {lower: -170, upper: 170}
    mass: 7.390
    com: [0.3071, -0.0408, 0.0699]
    inertia: {xx: 0.09297, yy: 0.8881, zz: 0.8753, xy: -0.1203, yz: -0.0204, zx: 0.1411}
    motor: {encoder_ppr: 360, quadrature: 4, gear_ratio: 260, torque_constant: 55, max_current: 8.1,
            rotor_inertia: 57.4, coulomb: 47.3, stiction: 25.84, viscous: 0.34}
  - name: link5
    joint: revolute
    dh: {alpha: 60.91, a: 398.84, d: -471.59, theta: 0}
    limits: {lower: -170, upper: 170}
    mass: 5.987
    com: [0, -0.1326, 0.1507]
    inertia: {xx: 0.8284, yy: 0.7019, zz: 0.1317, xy: 0.00009, yz: 0.26852, zx: 0.00016}
    motor: {encoder_ppr: 1000, quadrature: 4, gear_ratio: 160, torque_constant: 32, max_current: 3.1,
            rotor_inertia: 2.43, coulomb: 10.24, stiction: 8.2, viscous: 0.09}
  - name: link6
    joint: revolute
    dh: {alpha: 59.88, a: 0.0, d: 578.21, theta: 0}
    limits: {lower: -170, upper: 170}
    mass: 2.557
    com: [0.0919, -0.0343, -0.0882]
    # Table B-4 prints Izx = "0.13028 2" (a stray digit from the scan); 0.13028 is used.
    inertia: {xx: 0.67522, yy: 0.69288, zz: 0.03904, xy: -0.00914, yz: -0.04921, zx: 0.13028}
    motor: {encoder_ppr: 1000, quadrature: 4, gear_ratio: 160, torque_constant: 32, max_current: 3.1,
            rotor_inertia: 2.43, coulomb: 10.24, stiction: 8.2, viscous: 0.09}
  - name: link7
    joint: revolute
    dh: {alpha: -75.47, a: 135.59, d: -145.05, theta: 0}
    limits: {lower: -170, upper: 170}
    mass: 0.200
    com: [0.06345, 0, -0.0034]
    inertia: {xx: 0.004435, yy: 0.005547, zz: 0.001136, xy: 0.0, yz: 0.0, zx: -0.00189}
    motor: {encoder_ppr: 1000, quadrature: 4, gear_ratio: 110, torque_constant: 5.76, max_current: 4.1,
            rotor_inertia: 0.11, coulomb: 0.92, stiction: 0.74, viscous: 0.02}
# Table B-6: interface cards, the same for all seven joints.
interface: {encoder_bits: 32, amplifier_gain: 1.2, amplifier_max_current: 12, dac_bits: 12,
            dac_max_voltage: 10}
# Table B-6: JR3 force/torque sensor, 14-bit receiver card, ranges fx,fy = 200 N, fz = 400 N, m = 12.5 Nm.
force_sensor: {adc_bits: 14, max_force: [200, 200, 400], max_torque: [12.5, 12.5, 12.5]}
# Collision model (thesis Section 3.3.1, Figure 3.16): "the links and the actuator units are modeled by
# 14 cylinders in total, the fourth link having the maximum number of 4 sub-links. The end-effector and
# the tool attached to it are enclosed in a sphere." Radii, lengths and attachments are figure-only
# (THESIS-SPEC A.8, Q-23): this set is our reconstruction from Table B-1's geometry and Table B-2/B-3's
# masses, lengths in mm in each link frame {i}:
# - each link i carries the actuator unit of joint i+1 (its stator), a cylinder on axis z_{i+1} centred
#   at the origin of frame {i+1}: radius and half-length 80 mm for joints 2-4 (rotor inertias 57 kg m^2
#   at the output, Table B-5), 60 mm for joints 5-7; joint 1's unit sits in the base pedestal;
# - link tubes (radius 50) follow the DH path to the next origin: along x_i over a_i, then along
#   z_{i+1} over d_{i+1}, where longer than 50 mm (link 6: one tube straight to the origin of {7});
# - links 1, 3 and 4, whose centres of mass lie far off that path (Table B-3), get a body cylinder from
#   their frame origin to 1.5 x their CoM, of the radius of a solid aluminium cylinder (2700 kg/m^3) of
#   the link's mass and that length, kept within 50-130 mm;
# - link 7 (0.2 kg) has no cylinder of its own: the tool sphere, centred 100 mm along x7 with radius
#   150 mm, holds joint 7's flange, the JR3 sensor and the tool point (x7 = 234.44).
# Cylinders leaving a frame origin start outside the unit of the joint there (they would otherwise
# always overlap the unit's neighbours). That gives 2 + 2 + 2 + 4 + 2 + 2 = 14 cylinders (link 4: four)
# and one sphere. The base pedestal (radius 150, holding joint 1's unit) ends at 700 mm, 252 mm below
# frame {1}'s origin: the height at which link 3's units meet it just past joint 2's +35 deg software
# limit with the other joints at the isotropic configuration (first contact at q2 = 36 deg), the
# limit's stated purpose (Section 3.4.4: it prevents self-collision with the base). A pedestal up to
# 800 mm would be met at q2 = 28 deg, inside that limit.
# Self-collision pairs: every two bodies that are not adjacent (pairs: auto, less the two below), as
# the thesis checks links against each other and against the base.
collision:
  base:
    - cylinder: {p0: [0, 0, 0], p1: [0, 0, 700], radius: 150}   # pedestal (joint 1's unit below frame {1})
  links:
    link1:
      - cylinder: {p0: [0.0, -87.6, -54.1], p1: [0.0, 48.6, 30.0], radius: 80}   # unit of joint 2 on axis z2
      - cylinder: {p0: [0.2, -64.4, -47.5], p1: [0.7, -241.1, -177.9], radius: 96}   # body towards the CoM (17.313 kg)
    link2:
      - cylinder: {p0: [231.1, -14.8, -40.5], p1: [231.1, 40.0, 109.9], radius: 80}   # unit of joint 3 on axis z3
      - cylinder: {p0: [80.0, 0.0, 0.0], p1: [231.1, 0.0, 0.0], radius: 50}   # tube along x2 (a = 231.13)
    link3:
      - cylinder: {p0: [0.0, 77.2, 21.1], p1: [0.0, -77.2, -21.1], radius: 80}   # unit of joint 4 on axis z4
      - cylinder: {p0: [-0.5, -48.6, -63.6], p1: [-1.6, -176.4, -230.8], radius: 127}   # body towards the CoM (28.586 kg)
    link4:
      - cylinder: {p0: [398.8, 464.5, -258.4], p1: [398.8, 359.7, -200.1], radius: 60}   # unit of joint 5 on axis z5
      - cylinder: {p0: [80.0, 0.0, 0.0], p1: [398.8, 0.0, 0.0], radius: 50}   # tube along x4 (a = 398.84)
      - cylinder: {p0: [398.8, 0.0, 0.0], p1: [398.8, 412.1, -229.3], radius: 50}   # tube along z5 (d = -471.59)
      - cylinder: {p0: [77.4, -10.3, 17.6], p1: [460.6, -61.2, 104.8], radius: 50}   # body towards the CoM (7.39 kg)
    link5:
      - cylinder: {p0: [0.0, -448.2, 260.0], p1: [0.0, -552.0, 320.3], radius: 60}   # unit of joint 6 on axis z6
      - cylinder: {p0: [0.0, -51.9, 30.1], p1: [0.0, -500.1, 290.2], radius: 50}   # tube along z6 (d = 578.21)
    link6:
      - cylinder: {p0: [135.6, -198.5, -51.4], p1: [135.6, -82.3, -21.3], radius: 60}   # unit of joint 7 on axis z7
      - cylinder: {p0: [41.0, -42.4, -11.0], p1: [135.6, -140.4, -36.4], radius: 50}   # tube to the origin of {7}
  tool:
    - sphere: {center: [-134.44, 0, 0], radius: 150}   # in {T} (= TransX(234.44) after {7}): centre at x7 = 100
  pairs: auto
  # Frames {3} and {4} coincide (a3 = d4 = 0) and {1}, {2} nearly so (a1 = 0, d2 = -22.91): links 1 and 3
  # have no length of their own, so the bodies on either side of them touch at the shoulder and the
  # elbow by construction, like adjacent ones.
  exclude: [[base, link2], [link2, link4]]
