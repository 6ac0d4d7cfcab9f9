# The paper's case study (Sec. 4) under random currents, buoyancy errors, initial-estimate errors
# and sensor-noise seeds, with the adaptation of Eq. (16) on and off: how much does adaptation
# help, and when does the task fail?
#
#     uvms campaign run campaigns/paper_robustness.yaml --out out/robustness
#     uvms campaign report out/robustness
#     uvms campaign replay campaigns/paper_robustness.yaml CASE_ID --out out/case
#
# Each draw is run twice, adaptation on and off (a paired comparison: same current, buoyancy
# error, estimates and noise). Format: python/uvms/campaign/spec.py; README "Campaigns".
uvms_campaign: 1
name: paper_robustness
# the case study with sensor noise (INS/DVL, AHRS, encoders) and projection bounds on theta_hat
base: ../scenarios/faults/sensor_noise.yaml
seed: 2026
draws: 200
parameters:
  adaptation: {path: "controller.bodies.*.adapt", grid: [true, false]}
  # the current of Eq. (19) is 0.32 m/s; here up to 0.5 m/s in any horizontal direction
  current_speed: {dist: uniform, low: 0.0, high: 0.5}  # [m/s]
  current_direction_deg: {dist: uniform, low: 0.0, high: 360.0}  # NED: 0 north, 90 east
  # plant vehicle volume (1 + e) x nominal: 1 % is 535 N of unmodelled buoyancy
  buoyancy_error: {path: faults.buoyancy_error, dist: uniform, low: -0.02, high: 0.02}
  # initial estimates: the scenario's (1.3 x the true restoring parameters) times this factor
  estimate_factor: {path: "controller.bodies.*.theta_hat0", op: scale, dist: uniform, low: 0.5, high: 1.5}
  noise_seed: {path: faults.seed, dist: integers, low: 0, high: 1000000}
derived:
  plant.environment.current_W: {horizontal_polar: [current_speed, current_direction_deg]}
# the task fails if the end effector ends more than 2 cm from its goal (the paper's run: 9.2 mm)
# or strays more than 15 cm from its path (the paper's run: 96 mm)
success:
  ee_position_error_final_m: {max: 0.02}
  ee_position_error_max_m: {max: 0.15}
