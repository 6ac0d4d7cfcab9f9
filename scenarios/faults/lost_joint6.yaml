# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: joint 6 torque lost at 20 s.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_lost_joint6
faults:
  lost_joint: 6
  lost_joint_time: 20
