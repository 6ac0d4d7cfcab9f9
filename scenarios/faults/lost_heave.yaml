# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: vehicle heave force lost at 20 s.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_lost_heave
faults:
  lost_vehicle_direction: 2
  lost_vehicle_direction_time: 20
