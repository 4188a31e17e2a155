# The example line's (scenarios/example_line.yaml) curve C03: the leading outer wheel on R 150 m at 11 m/s,
# mu0 0.2, as `cosim network` wrote it (its curving section set to null: the contact below is that
# curving's), with its flange patch. Its one unstable mode, (4,0) at 1972 Hz, grows at about 3.5 1/s: the
# pulse run spends about 2 s in linear growth before its limit cycle.
title: leading outer wheel, R 150 m, 11 m/s, mu0 0.2 (class158)
source: steady-state curving (R150_cant2p866_V11_inc20.yaml, mu0 0.2); squeal model
  of Section 7.3.1
description: 'leading outer wheel (left-hand) from the steady-state curving: vehicle-dynamics
  creepages gamma1 -0.149 %, gamma2 1.541 %, gamma6 1.114 1/m, sign-flipped for the
  squeal model'
curving: null
wheel:
  definition: class158_wheel_right.yaml
  side: left
  contact_position_m:
    lateral: 0.0321642828598535
    vertical: 0.004878482528432588
rail:
  definition: uic60_rail.yaml
  contact_position_m:
    lateral: 0.028520254064213456
    vertical: 0.003619170153857523
contact:
  normal_load_N: 63075.13025365537
  rolling_speed_m_s: 11.0
  semi_axes_m:
    a: 0.007262769501784526
    b: 0.003748820197903995
  hertz_stiffness_N_m: null
  contact_angle_deg: 27.91253475927975
  creepages:
    longitudinal: 0.0014869796191714938
    lateral: -0.015410671288617697
    spin_per_m: -1.1142550137720197
  friction:
    mu0: 0.2
    falling_ratio: 0.3
    saturation_coefficient: 0.005
  material:
    shear_modulus_Pa: 81000000000.0
    poisson_ratio: 0.3
  second_patch:
    normal_load_N: 4966.356681242441
    semi_axes_m:
      a: 0.002568666530665326
      b: 0.001752106677341398
    hertz_stiffness_N_m: null
    contact_angle_deg: 6.773264954021712
    creepages:
      longitudinal: -0.007426961088699042
      lateral: -0.013594536876714948
      spin_per_m: -0.2855438612928178
    wheel_contact_position_m:
      lateral: 0.0167293261855999
      vertical: 0.0011605122303392254
    rail_contact_position_m:
      lateral: 0.012956850009645873
      vertical: 0.00031678849509228263
time_domain:
  blocks: native
  until: limit_cycle
acoustics:
  distance_m: 7.5
  directivity: false
