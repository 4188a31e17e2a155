# The example line's (scenarios/example_line.yaml) curve C02: the leading inner wheel on R 120 m at 10 m/s,
# mu0 0.3, as `cosim network` wrote it (its curving section set to null: the contact below is that
# curving's). Its limit cycle at 416 Hz, (2,0), is modulated: its window peaks wander by about 6 %.
title: leading inner wheel, R 120 m, 10 m/s, mu0 0.3 (class158)
source: steady-state curving (R120_cant2p866_V10_inc20.yaml, mu0 0.3); squeal model
  of Section 7.3.1
description: 'leading inner wheel (right-hand) from the steady-state curving: vehicle-dynamics
  creepages gamma1 -0.000 %, gamma2 1.575 %, gamma6 -0.024 1/m, sign-flipped for the
  squeal model'
curving: null
wheel:
  definition: class158_wheel_right.yaml
  side: right
  contact_position_m:
    lateral: 0.019322793993217062
    vertical: -0.0003019319395741147
rail:
  definition: uic60_rail.yaml
  contact_position_m:
    lateral: 0.010413936433941664
    vertical: 0.00016534472531274763
contact:
  normal_load_N: 53371.773326932765
  rolling_speed_m_s: 10.0
  semi_axes_m:
    a: 0.00641559198714992
    b: 0.0027739546173317395
  hertz_stiffness_N_m: null
  contact_angle_deg: -0.7753485788959239
  creepages:
    longitudinal: 4.693071559635012e-06
    lateral: -0.01574619505918636
    spin_per_m: 0.02414635837524784
  friction:
    mu0: 0.3
    falling_ratio: 0.3
    saturation_coefficient: 0.005
  material:
    shear_modulus_Pa: 81000000000.0
    poisson_ratio: 0.3
time_domain:
  blocks: native
  until: limit_cycle
acoustics:
  distance_m: 7.5
  directivity: false
