title: Class 158 leading bogie on four curves, mu0 0.3 and 0.4 (Tables 7-4 to 7-6)
source: Huang (2007) Sections 7.3-7.5; curving of Tables 7-1/7-2 (scenarios/curving_*.yaml); falling law
  lambda 0.3, kappa 0.005 (Section 7.3.1); damping x10/x50 on the flexible modes with the 0.01 cap of
  Case 12 (Section 5.7.5); falling ratio 0.1 (Section 7.5); the curving's contacts are the half-space patches
  on the S1002 / UIC 60 profiles (docs/contact-patches.md)
description: Curving -> the four contacts of the leading bogie as squeal cases -> stability, the time
  domain until its limit cycle (at most 10 s) and the A-weighted SPL of the limit cycle at 7.5 m per wheel. Run
  with `cosim bogie-squeal`. Each wheel's squeal contact is its patch of the largest normal force, as its equivalent ellipse; a wheel with more patches adds
  its next most loaded one as its second patch (in the stability and the time domain);
  bogie_squeal_class158_hertz is the same study with one Hertz ellipse per wheel.
kind: bogie_squeal
curves:
  - curving_R150_V6.yaml
  - curving_R150_V10.yaml
  - curving_R200_V8.yaml
  - curving_R300_V12.yaml
frictions: [0.3, 0.4]
contact_model: non_hertzian
squeal:
  wheel_definition: class158_wheel_right.yaml
  rail_definition: uic60_rail.yaml
  falling_ratio: 0.3
  saturation_coefficient: 0.005
  squeal_threshold_dBA: 80.0
variants:
  - name: damping_x10
    frictions: [0.3]
    set: {wheel.damping_factor: 10.0, wheel.damping_cap: 0.01}
  - name: damping_x50
    frictions: [0.3]
    set: {wheel.damping_factor: 50.0, wheel.damping_cap: 0.01}
  - name: falling_ratio_0.1
    frictions: [0.3]
    set: {contact.friction.falling_ratio: 0.1}
example: {curve: curving_R150_V10.yaml, friction: 0.3}
