# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: vehicle volume +2 % (plant vs nominal) from t = 0.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_buoyancy_error
faults:
  buoyancy_error: 0.02
  buoyancy_error_time: 0
