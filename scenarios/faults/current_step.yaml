# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: current steps from [0.1, 0.3, 0] to [0.3, 0.3, 0] m/s at 20 s.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_current_step
faults:
  current_step_W: [0.3, 0.3, 0]
  current_step_time: 20
