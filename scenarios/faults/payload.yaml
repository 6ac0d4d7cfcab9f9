# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: 20 kg, 10 L payload picked up at 20 s.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_payload
faults:
  payload_mass: 20
  payload_volume: 0.01
  payload_time: 20
