# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: the same limits, adaptation at 0.1 × its rate while saturated.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_saturation_slow
controller:
  adaptation_scale_when_saturated: 0.1
faults:
  h0_max: [500, 500, 900, 500, 650, 500]
  tau_max: [300, 500, 200, 50, 50, 50]
