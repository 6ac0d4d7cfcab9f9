# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: tight limits |h0| ≤ [72, 436, 963] N, [322, 701, 95] N m; |τ| ≤ [183, 510, 100, 5, 6, 1] N m.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_saturation_tight
faults:
  h0_max: [72, 436, 963, 322, 701, 95]
  tau_max: [183, 510, 100, 5, 6, 1]
