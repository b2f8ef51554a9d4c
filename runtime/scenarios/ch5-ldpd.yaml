# S5-L1, S5-L2, H5-L3 (thesis Section 5.4.2.2, Figures 5.16-5.19; THESIS-SPEC E.2, E.3): the LDPD
# joint controller tau = M(q)[qdd_d + Kv (qd_d - qd) + Kp (q_d - q)] + C qd + G + f^ on REDIESTRO's
# full plant (Table B-5 stiction, Coulomb and viscous friction, Tables B-5/B-6 actuators and DAC,
# quantised encoders with finite-difference rates, controller at 200 Hz: E.1), with the deliberately
# low gains Kp = 10, Kv = 6.3 (omega 3.16 rad/s, zeta ~ 1 per decoupled joint). The thesis plots
# joint 2's tracking error.
# Variants: exact (f^ = the plant's friction model with its parameters: the error essentially
# converges to zero, Fig 5.17), friction-1.3 (f^ = 1.3 f: degraded, Fig 5.18), both at the hardware
# run's gains (the thesis' simulations used 10 / 6.3 too, Fig 5.19), so a third run at those gains would
# repeat friction-1.3; the third variant, higher-gains, shows instead the thesis' conclusion of the comparison ("raising
# gains improves tracking"): f^ = 1.3 f at the ERC gains of the Chapter 5 AHIC study, Kp = 100, Kv = 20
# (E.3) per joint.
# Chosen (the thesis gives no trajectory, duration or initial state, Q-55): from the isotropic
# configuration (Table B-1) joints 1-4 by 20 deg (joint 2: -20 deg, away from its +35 deg limit) in
# 3 s (fifth-order rest-to-rest), held 1 s, back in 3 s, held to 9 s: two reversals through zero
# speed, where stiction and Coulomb friction act. Joints 5-7 are held: at Kp = 10 their decoupled
# stiffness M_ii Kp (about 25 N m/rad for joint 7, rotor inertia included) is below what their
# stiction (8.2 N m, Table B-5) needs for a 20 deg move, so they would not break away at all (the
# compensation acts only on a measured rate); joint 2's is about 600 N m/rad.
scenario: ch5-ldpd
description: S5-L1/L2 LDPD joint control (Kp 10, Kv 6.3), friction compensation exact / 1.3 f, and higher gains
duration_s: 9
initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
cframe: {origin: tool}
plant: {model: dynamic, rate_hz: 1000, friction: true, actuators: true, encoders: true}
sensor: {filter: none}
controller:
  mode: ldpd
  rate_hz: 200
  kp: 10
  kv: 6.3
  friction_compensation: true
  friction_scale: 1.0
  jla: {enabled: false}
  joint_task:
    segments:
      - {t0: 0.5, t1: 3.5, q_deg: [20, -31.01, 111.94, 133.93, -2.26, 150.25, 63.76]}
      - {t0: 4.5, t1: 7.5, q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}
variants:
  exact: {}
  friction-1.3: {controller: {friction_scale: 1.3}}
  higher-gains: {controller: {friction_scale: 1.3, kp: 100, kv: 20}}
plot: force
measure: [joints, ldpd]
