# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: 8 thrusters (test layout), limits +1500 / -1200 N, tau 0.05 s, allocated.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_thrusters
thrusters:
  layout:
    name: paper_test
    thrusters:
      - {name: front_right_horizontal, position: [1.56, 0.444, 0.255], axis: [-0.7071067811865476, 0.7071067811865476, 0.0], max_forward: 1500.0, max_reverse: 1200.0, time_constant: 0.05}
      - {name: front_left_horizontal, position: [1.56, -0.444, 0.255], axis: [-0.7071067811865476, -0.7071067811865476, 0.0], max_forward: 1500.0, max_reverse: 1200.0, time_constant: 0.05}
      - {name: rear_right_horizontal, position: [-1.56, 0.444, 0.255], axis: [0.7071067811865476, 0.7071067811865476, 0.0], max_forward: 1500.0, max_reverse: 1200.0, time_constant: 0.05}
      - {name: rear_left_horizontal, position: [-1.56, -0.444, 0.255], axis: [0.7071067811865476, -0.7071067811865476, 0.0], max_forward: 1500.0, max_reverse: 1200.0, time_constant: 0.05}
      - {name: front_right_vertical, position: [1.2, 0.872, 0.0], axis: [0.0, 0.0, 1.0], max_forward: 1500.0, max_reverse: 1200.0, time_constant: 0.05}
      - {name: front_left_vertical, position: [1.2, -0.872, 0.0], axis: [0.0, 0.0, 1.0], max_forward: 1500.0, max_reverse: 1200.0, time_constant: 0.05}
      - {name: rear_right_vertical, position: [-1.2, 0.872, 0.0], axis: [0.0, 0.0, 1.0], max_forward: 1500.0, max_reverse: 1200.0, time_constant: 0.05}
      - {name: rear_left_vertical, position: [-1.2, -0.872, 0.0], axis: [0.0, 0.0, 1.0], max_forward: 1500.0, max_reverse: 1200.0, time_constant: 0.05}
