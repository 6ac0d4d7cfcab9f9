# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: measurement delay of 5 control periods (5 ms).
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_delay
faults:
  delay_periods: 5
