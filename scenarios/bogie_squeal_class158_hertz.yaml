title: Class 158 leading bogie on four curves, mu0 0.3 and 0.4, one Hertz ellipse per wheel
source: Huang (2007) Sections 7.3-7.5 as scenarios/bogie_squeal_class158.yaml, with the curving's contacts as one
  Hertz ellipse per wheel at the rigid contact point (the thesis' own contact model) instead of the half-space
  patches on the S1002 / UIC 60 profiles (docs/contact-patches.md)
description: The base case of bogie_squeal_class158.yaml (no variants) with contact_model hertz, so that the two
  contact models can be set side by side (`cosim bogie-squeal bogie_squeal_class158_hertz`). On new S1002 / UIC 60
  every curving contact is outside Hertz's assumptions (docs/curving.md); the flange root's ellipse is the one the
  non-Hertzian patches replace.
kind: bogie_squeal
curves:
  - curving_R150_V6.yaml
  - curving_R150_V10.yaml
  - curving_R200_V8.yaml
  - curving_R300_V12.yaml
frictions: [0.3, 0.4]
contact_model: hertz
squeal:
  wheel_definition: class158_wheel_right.yaml
  rail_definition: uic60_rail.yaml
  falling_ratio: 0.3
  saturation_coefficient: 0.005
  squeal_threshold_dBA: 80.0
example: {curve: curving_R150_V10.yaml, friction: 0.3}
