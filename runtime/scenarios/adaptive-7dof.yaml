# adaptive-7dof (issue 10; THESIS-SPEC C.4, C.5 carried to REDIESTRO, which the thesis never did:
# "an extension ... to the 3D workspace of a 7-DOF manipulator", Conclusions): the AHIC with the
# Slotine-Li inner loop (4.3.14 / 4.3.16 on the generated regressor Y over REDIESTRO's base inertial
# parameters) doing the Table 5-3 contact and a free-space tracking excursion twice
# (adaptive-7dof.pptf), the plant carrying a 2 kg payload at the tool the controller does not know
# (plant.payload: runtime.payload.plant_robot merges it into link 7; the JR3 sees the contact force
# only). Variants:
# - exact-model: computed torque with the plant's true parameters (theta: plant, gamma 0);
# - wrong-model: the robot file's parameters with every link mass and first moment +30 %, no payload,
#   fixed (gamma 0);
# - adaptive: starting from wrong-model's parameters, a^-dot = -Gamma Y^T s (4.3.19) with projection;
# - adaptive-noise: adaptive with +-15 N uniform noise on the measured force (4.3.20-4.3.22: s then
#   settles in a residual set ~ delta / k_D, the estimates must stay bounded); exact-model-noise: the
#   same noise on the exact model, the reference for what the noise alone does (through the ACT,
#   whose free axes have Table 5-3's m^d = 1 kg, and the J^T F^ feed-forward).
# Chosen (nothing of this is in the thesis):
# - Lambda_x 10 1/s (position and orientation); K_D = about 20 M_ii(q0) (a time constant M_ii / K_D of
#   0.05 s: 400, 1200, 1200, 1200, 70, 50, 5 N m s/rad); Gamma 2 I (SI units of each base parameter);
#   the projection box |a^_k - a^_k(0)| <= 2 |a^_k(0)| + 0.5 (relative 2, absolute 0.5, SI), positive-
#   only ones >= 0: the unknown payload changes link 7's parameters by more than their own size (with
#   relative 1, absolute 0.05 the adaptive run ends at 19 mm free-space error, wrong-model's 22 mm).
# - the payload: 2 kg, centre 50 mm along x_T, inertia of a 2 kg, 50 mm x 100 mm cylinder about it.
# - the plant without joint friction (the inertial model error is the subject; friction compensation
#   is ch5-ldpd's), with the actuators (DAC, current limits) and encoders of Tables B-5/B-6; JR3
#   125 Hz stage as table5-3.yaml; controller 200 Hz; the reference's W_v = I (ca_reference takes one
#   value), W_P 1000, W_O 100 (the defaults).
scenario: adaptive-7dof
description: REDIESTRO, Slotine-Li AHIC with an unknown 2 kg payload and +30 % mass errors; exact / wrong / adaptive
task: adaptive-7dof.pptf
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}   # isotropic configuration (Table B-1)
cframe: {origin: tool, offset: [0, 0, -0.05], rpy_deg: [180, 0, 0]}  # surface 5 cm below the tool, z_C down
environment:
  surface: {frame: C, point: [0, 0, 0], normal: [0, 0, -1], stiffness: 10000}
plant:
  model: dynamic
  rate_hz: 1000
  friction: false
  actuators: true
  encoders: true
  payload: {mass_kg: 2.0, com: [0.05, 0, 0], inertia: [[0.000625, 0, 0], [0, 0.0020, 0], [0, 0, 0.0020]]}
sensor: {filter: "125"}
controller:
  mode: slotine-li
  rate_hz: 200
  wv: 1
  lambda_x: 10
  kd: [400, 1200, 1200, 1200, 70, 50, 5]
  gamma: 0
  theta: {mass_scale: 1.3, first_moment_scale: 1.3}
  projection: {relative: 2, absolute: 0.5}
variants:
  exact-model: {controller: {theta: plant}}
  wrong-model: {}
  adaptive: {controller: {gamma: 2}}
  adaptive-noise: {controller: {gamma: 2}, sensor: {noise_n: 15}}
  exact-model-noise: {controller: {theta: plant}, sensor: {noise_n: 15}}
plot: force
measure: [errors, adaptive]
