# The paper's case study with projection bounds on theta_hat (the base,
# projection.yaml) and one fault: white noise: p0 2 cm, attitude 0.1°, ν0 1 cm/s and 1e-3 rad/s, q 1e-4 rad, q̇ 1e-3 rad/s.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
base: projection.yaml
name: paper_sensor_noise
faults:
  noise_p0_W: [0.02, 0.02, 0.02]
  noise_attitude: [0.0017453292519943296, 0.0017453292519943296, 0.0017453292519943296]
  noise_nu0: [0.01, 0.01, 0.01, 0.001, 0.001, 0.001]
  noise_q: [1e-04, 1e-04, 1e-04, 1e-04, 1e-04, 1e-04]
  noise_qdot: [0.001, 0.001, 0.001, 0.001, 0.001, 0.001]
