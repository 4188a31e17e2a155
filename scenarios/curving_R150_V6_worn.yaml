# Written by hand: the sample worn profiles of scenarios/profiles/ (generated stand-ins, not measurements).
title: Class 158 steady-state curving, R = 150 m, 6 m/s, cant 1.4 deg, worn wheel and rail (sample profiles)
source: Huang (2007) thesis, Tables 7-1 and 7-2 (curve, vehicle Table D-1); profiles from scenarios/generate_sample_profiles.py
description: >-
  The curve of curving_R150_V6.yaml on the sample worn profiles: S1002 with 0.8 mm hollow tread
  wear on a UIC 60 head worn 0.3 mm on the crown and 0.8 mm at the gauge corner, both with 0.015 mm
  of simulated measurement noise. An example of measured profiles (docs/contact-geometry.md), not
  a case of the thesis.
kind: curving
vehicle: {parameters: class158}
curve: {radius_m: 150.0, speed_m_s: 6.0, cant_deg: 1.4, friction: 0.3}
integration: {settle_s: 1.0}    # RK4 from rest before Newton: 0.5 s is not close enough to the steady state here
track:
  rail_inclination: 20.0
  wheel_profile: profiles/s1002_hollow_worn.csv
  rail_profile: profiles/uic60_worn.csv
