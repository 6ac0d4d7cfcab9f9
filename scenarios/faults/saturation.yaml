# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: actuator limits |h0| ≤ [500, 500, 900] N, [500, 650, 500] N m; |τ| ≤ [300, 500, 200, 50, 50, 50] N m.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_saturation
faults:
  h0_max: [500, 500, 900, 500, 650, 500]
  tau_max: [300, 500, 200, 50, 50, 50]
