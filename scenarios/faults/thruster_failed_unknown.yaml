# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml, through thrusters.yaml) and one fault: thruster 4 fails at 20 s, the allocator is not told.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: thrusters.yaml
name: paper_thruster_failed_unknown
thrusters:
  faults:
    - {thruster: 4, time: 20.0, state: failed, allocator_informed: false}
