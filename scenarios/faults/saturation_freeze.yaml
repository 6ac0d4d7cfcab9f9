# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: the same limits, adaptation frozen while saturated.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_saturation_freeze
controller:
  freeze_adaptation_when_saturated: true
faults:
  h0_max: [500, 500, 900, 500, 650, 500]
  tau_max: [300, 500, 200, 50, 50, 50]
