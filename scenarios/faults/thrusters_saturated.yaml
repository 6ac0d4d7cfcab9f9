# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml, through thrusters.yaml) and one fault: the same thrusters at +410 / -328 N, adaptation frozen on limited DOFs.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: thrusters.yaml
name: paper_thrusters_saturated
controller:
  freeze_adaptation_when_saturated: true
thrusters:
  layout:
    name: paper_test
    thrusters:
      - {name: front_right_horizontal, position: [1.56, 0.444, 0.255], axis: [-0.7071067811865476, 0.7071067811865476, 0.0], max_forward: 410.0, max_reverse: 328.0, time_constant: 0.05}
      - {name: front_left_horizontal, position: [1.56, -0.444, 0.255], axis: [-0.7071067811865476, -0.7071067811865476, 0.0], max_forward: 410.0, max_reverse: 328.0, time_constant: 0.05}
      - {name: rear_right_horizontal, position: [-1.56, 0.444, 0.255], axis: [0.7071067811865476, 0.7071067811865476, 0.0], max_forward: 410.0, max_reverse: 328.0, time_constant: 0.05}
      - {name: rear_left_horizontal, position: [-1.56, -0.444, 0.255], axis: [0.7071067811865476, -0.7071067811865476, 0.0], max_forward: 410.0, max_reverse: 328.0, time_constant: 0.05}
      - {name: front_right_vertical, position: [1.2, 0.872, 0.0], axis: [0.0, 0.0, 1.0], max_forward: 410.0, max_reverse: 328.0, time_constant: 0.05}
      - {name: front_left_vertical, position: [1.2, -0.872, 0.0], axis: [0.0, 0.0, 1.0], max_forward: 410.0, max_reverse: 328.0, time_constant: 0.05}
      - {name: rear_right_vertical, position: [-1.2, 0.872, 0.0], axis: [0.0, 0.0, 1.0], max_forward: 410.0, max_reverse: 328.0, time_constant: 0.05}
      - {name: rear_left_vertical, position: [-1.2, -0.872, 0.0], axis: [0.0, 0.0, 1.0], max_forward: 410.0, max_reverse: 328.0, time_constant: 0.05}
