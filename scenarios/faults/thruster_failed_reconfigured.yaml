# The paper's case study (scenarios/paper.yaml) with projection bounds on theta_hat
# and one fault: thruster 4 fails at 20 s, the allocator is told.
# Written by `uvms faults --scenarios scenarios/faults` (python/uvms/faults.py).
# uvms scenario (format 1): one closed-loop study, read by uvms-rt and by Python
# (uvms.load_scenario) through the same C++ loader, cpp/include/uvms/io/scenario.hpp.
# Conventions: NED inertial frame, twists [linear; angular], wrenches [force;
# moment], quaternions [eta, eps] scalar first, body 0 = vehicle, 1..n = links.
# A matrix is a list of rows or {diagonal: [...]}; .inf means no limit.
uvms_scenario: 1
name: paper_thruster_failed_reconfigured

# --- the simulated system ---------------------------------------------------------
plant:
  name: paper
  environment:
    rho: 1000  # water density [kg/m^3]
    g: 9.81  # [m/s^2]
    current_W: [0.1, 0.3, 0]  # ocean current, inertial NED [m/s]
  vehicle:  # body 0
    name: vehicle
    mass: 5454.54  # [kg], > 0
    r_G: [0, 0, 0.061]  # centre of gravity, body frame [m]
    I_G:  # inertia about the CoG [kg m^2], SPD
      - [2017.70365666, 13.58, 13.58]
      - [13.58, 13566.70365666, 13.58]
      - [13.58, 13.58, 13587]
    volume: 5.45454  # displaced volume [m^3], > 0
    r_B: [0, 0, 0]  # centre of buoyancy [m]
    M_A:  # added mass about the origin, symmetric PSD
      - [565.7, 0, 0, 0, 0, 0]
      - [0, 4094.1, 0, -47.34, 0, -473.4]
      - [0, 0, 17865.2, 0, 2682.8, 0]
      - [0, -47.34, 0, 2091, 0, 71.09]
      - [0, 0, 2682.8, 0, 35546.6, 0]
      - [0, -473.4, 0, 71.09, 0, 7109.3]
    damping:
      D_lin: {diagonal: [100, 400, 400, 2170, 1500, 1500]}  # linear damping [N s/m, N m s]
      D_quad: [54.1, 702, 843, 0, 3921, 3267]  # diagonal quadratic damping
      drag_norm: 0  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
      r_D: [0, 0, 0]  # damping reference point [m]
  mount:  # arm base (DH frame 0) in the vehicle frame
    R: {diagonal: [1, 1, 1]}
    r: [0, 0, 1.5]  # [m]
  joints:  # standard DH: A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha) [m, rad]
    - {type: revolute, a: 0.15, alpha: -1.5707963267948966, d: 0, theta: 0, friction: 30}
    - {type: revolute, a: 0.61, alpha: 0, d: 0, theta: 0, friction: 20}
    - {type: revolute, a: 0.11, alpha: -1.5707963267948966, d: 0, theta: 0, friction: 5}
    - {type: revolute, a: 0, alpha: 1.5707963267948966, d: 0.61, theta: 0, friction: 10}
    - {type: revolute, a: 0, alpha: -1.5707963267948966, d: -0.113, theta: 0, friction: 5}
    - {type: revolute, a: 0, alpha: 0, d: 0.103, theta: 0, friction: 6}
  links:  # bodies 1..n, each in its DH frame
    -
      name: link1
      mass: 80  # [kg], > 0
      r_G: [-0.15, 0.425, 0]  # centre of gravity, body frame [m]
      I_G: {diagonal: [100, 30, 100]}  # inertia about the CoG [kg m^2], SPD
      volume: 0.10681415022205297  # displaced volume [m^3], > 0
      r_B: [-0.15, 0.425, 0]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [106.81415022205297, 0, 0, 0, 0, -45.39601384437251]
        - [0, 8, 0, 0, 0, -1.2]
        - [0, 0, 106.81415022205297, 45.39601384437251, 16.022122533307947, 0]
        - [0, 0, 45.39601384437251, 26.863305883858317, 6.809402076655877, 0]
        - [0, 0, 16.022122533307947, 6.809402076655877, 2.403318379996192, 0]
        - [-45.39601384437251, -1.2, 0, 0, 0, 27.043305883858316]
      damping:
        D_lin: {diagonal: [0.4, 0.4, 0.4, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0, 0, 0, 0, 0, 0]  # diagonal quadratic damping
        drag_norm: 300  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [-0.15, 0.425, 0]  # damping reference point [m]
    -
      name: link2
      mass: 80  # [kg], > 0
      r_G: [-0.5, 0, 0]  # centre of gravity, body frame [m]
      I_G: {diagonal: [20, 80, 80]}  # inertia about the CoG [kg m^2], SPD
      volume: 0.031415926535897934  # displaced volume [m^3], > 0
      r_B: [-0.5, 0, 0]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [8, 0, 0, 0, 0, 0]
        - [0, 31.415926535897935, 0, 0, 0, -15.707963267948967]
        - [0, 0, 31.415926535897935, 0, 15.707963267948967, 0]
        - [0, 0, 0, 0, 0, 0]
        - [0, 0, 15.707963267948967, 0, 10.473981633974484, 0]
        - [0, -15.707963267948967, 0, 0, 0, 10.473981633974484]
      damping:
        D_lin: {diagonal: [0.4, 0.4, 0.4, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0, 0, 0, 0, 0, 0]  # diagonal quadratic damping
        drag_norm: 300  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [-0.5, 0, 0]  # damping reference point [m]
    -
      name: link3
      mass: 30  # [kg], > 0
      r_G: [-0.055, 0, 0]  # centre of gravity, body frame [m]
      I_G: {diagonal: [2, 0.5, 2]}  # inertia about the CoG [kg m^2], SPD
      volume: 0.014137166941154071  # displaced volume [m^3], > 0
      r_B: [-0.055, 0, 0]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [14.13716694115407, 0, 0, 0, 0, 0]
        - [0, 3, 0, 0, 0, -0.165]
        - [0, 0, 14.13716694115407, 0, 0.777544181763474, 0]
        - [0, 0, 0, 0.236, 0, 0]
        - [0, 0, 0.777544181763474, 0, 0.042764929996991066, 0]
        - [0, -0.165, 0, 0, 0, 0.245075]
      damping:
        D_lin: {diagonal: [0.4, 0.4, 0.4, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0, 0, 0, 0, 0, 0]  # diagonal quadratic damping
        drag_norm: 300  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [-0.055, 0, 0]  # damping reference point [m]
    -
      name: link4
      mass: 50  # [kg], > 0
      r_G: [0, -0.4, -3.735172737399427e-17]  # centre of gravity, body frame [m]
      I_G: {diagonal: [50, 9, 50]}  # inertia about the CoG [kg m^2], SPD
      volume: 0.02513274122871835  # displaced volume [m^3], > 0
      r_B: [0, -0.4, -3.735172737399427e-17]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [25.13274122871835, 0, 0, 0, -9.387512985362336e-16, 10.05309649148734]
        - [0, 5, 0, 1.8675863686997136e-16, 0, 0]
        - [0, 0, 25.13274122871835, -10.05309649148734, 0, 0]
        - [0, 1.8675863686997136e-16, -10.05309649148734, 5.701238596594936, 0, 0]
        - [-9.387512985362336e-16, 0, 0, 0, 3.50639825749085e-32, -3.7550051941449343e-16]
        - [10.05309649148734, 0, 0, 0, -3.7550051941449343e-16, 5.701238596594936]
      damping:
        D_lin: {diagonal: [0.4, 0.4, 0.4, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0, 0, 0, 0, 0, 0]  # diagonal quadratic damping
        drag_norm: 300  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [0, -0.4, -3.735172737399427e-17]  # damping reference point [m]
    -
      name: link5
      mass: 20  # [kg], > 0
      r_G: [0, -0.058, 6.919254415182546e-18]  # centre of gravity, body frame [m]
      I_G: {diagonal: [5, 4, 5]}  # inertia about the CoG [kg m^2], SPD
      volume: 0.014137166941154071  # displaced volume [m^3], > 0
      r_B: [0, -0.058, 6.919254415182546e-18]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [14.13716694115407, 0, 0, 0, 9.781865477575303e-17, 0.8199556825869362]
        - [0, 2, 0, -1.3838508830365091e-17, 0, 0]
        - [0, 0, 14.13716694115407, -0.8199556825869362, 0, 0]
        - [0, -1.3838508830365091e-17, -0.8199556825869362, 0.28355742959004226, 0, 0]
        - [9.781865477575303e-17, 0, 0, 0, 6.7683215894434635e-34, 5.673481976993676e-18]
        - [0.8199556825869362, 0, 0, 0, 5.6734819769936754e-18, 0.28355742959004226]
      damping:
        D_lin: {diagonal: [0.4, 0.4, 0.4, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0, 0, 0, 0, 0, 0]  # diagonal quadratic damping
        drag_norm: 300  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [0, -0.058, 6.919254415182546e-18]  # damping reference point [m]
    -
      name: link6
      mass: 25  # [kg], > 0
      r_G: [0, 0, -0.153]  # centre of gravity, body frame [m]
      I_G: {diagonal: [5, 5, 3.4]}  # inertia about the CoG [kg m^2], SPD
      volume: 0.00942477796076938  # displaced volume [m^3], > 0
      r_B: [0, 0, -0.153]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [9.42477796076938, 0, 0, 0, -1.441991027997715, 0]
        - [0, 9.42477796076938, 0, 1.441991027997715, 0, 0]
        - [0, 0, 2.5, 0, 0, 0]
        - [0, 1.441991027997715, 0, 0.4566246272836504, 0, 0]
        - [-1.441991027997715, 0, 0, 0, 0.4566246272836504, 0]
        - [0, 0, 0, 0, 0, 0]
      damping:
        D_lin: {diagonal: [0.4, 0.4, 0.4, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0, 0, 0, 0, 0, 0]  # diagonal quadratic damping
        drag_norm: 300  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [0, 0, -0.153]  # damping reference point [m]

# --- the controller's model (kinematics and feed-forward dynamics) -------------------
nominal:  # the plant's parameters, with this environment
  from_plant: true
  environment:
    rho: 1000  # water density [kg/m^3]
    g: 9.81  # [m/s^2]
    current_W: [0, 0, 0]  # ocean current, inertial NED [m/s]

# --- the modular adaptive controller, Eqs. (10)-(18) --------------------------------
controller:
  lambda_p0: 0.4  # Eq. (10) [1/s]
  lambda_o0: 0.6  # Eq. (10) [1/s]
  lambda: [0.9, 0.9, 0.9, 0.9, 0.9, 0.9]  # lambda_i, i = 1..n, Eq. (10) [1/s]
  feedforward: false  # add the nominal model's M nu_ref_dot + C nu_ref + D terms
  freeze_adaptation_when_saturated: false
  h0_max: [.inf, .inf, .inf, .inf, .inf, .inf]  # |h0| limits [N, N m]; commands are saturated to them
  tau_max: [.inf, .inf, .inf, .inf, .inf, .inf]  # |tau| limits [N m]
  bodies:  # n + 1 entries: the vehicle, then the links
    # body 0: vehicle
    -
      K_v: {diagonal: [9100, 9100, 9100, 9800, 9800, 9800]}  # Eq. (13), SPD
      K_theta: {diagonal: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [0, 0, 4243.26666582, 0, 0, 0, 0, 0, 0]  # initial estimates, Eq. (14)
      theta_min: [-9792.1538442, -9792.1538442, -9792.1538442, -9792.1538442, -9792.1538442, -9792.1538442, -9792.1538442, -9792.1538442, -9792.1538442]  # projection bounds
      theta_max: [9792.1538442, 9792.1538442, 9792.1538442, 9792.1538442, 9792.1538442, 9792.1538442, 9792.1538442, 9792.1538442, 9792.1538442]
    # body 1: link 1
    -
      K_v: {diagonal: [600, 600, 600, 800, 800, 800]}  # Eq. (13), SPD
      K_theta: {diagonal: [0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [51.29412866727624, -145.3333645572826, 0, 0, 0, 341.9608577818415, 0, 0, 0]  # initial estimates, Eq. (14)
      theta_min: [-789.1404410350189, -789.1404410350189, -789.1404410350189, -789.1404410350189, -789.1404410350189, -789.1404410350189, -789.1404410350189, -789.1404410350189, -789.1404410350189]  # projection bounds
      theta_max: [789.1404410350189, 789.1404410350189, 789.1404410350189, 789.1404410350189, 789.1404410350189, 789.1404410350189, 789.1404410350189, 789.1404410350189, 789.1404410350189]
    # body 2: link 2
    -
      K_v: {diagonal: [600, 600, 600, 800, 800, 800]}  # Eq. (13), SPD
      K_theta: {diagonal: [0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [-309.79634444384686, 0, 0, 0, 0, -619.5926888876937, 0, 0, 0]  # initial estimates, Eq. (14)
      theta_min: [-1429.829282048524, -1429.829282048524, -1429.829282048524, -1429.829282048524, -1429.829282048524, -1429.829282048524, -1429.829282048524, -1429.829282048524, -1429.829282048524]  # projection bounds
      theta_max: [1429.829282048524, 1429.829282048524, 1429.829282048524, 1429.829282048524, 1429.829282048524, 1429.829282048524, 1429.829282048524, 1429.829282048524, 1429.829282048524]
    # body 3: link 3
    -
      K_v: {diagonal: [600, 600, 600, 800, 800, 800]}  # Eq. (13), SPD
      K_theta: {diagonal: [0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [-11.126429049970419, 0, 0, 0, 0, -202.29870999946215, 0, 0, 0]  # initial estimates, Eq. (14)
      theta_min: [-500, -500, -500, -500, -500, -500, -500, -500, -500]  # projection bounds
      theta_max: [500, 500, 500, 500, 500, 500, 500, 500, 500]
    # body 4: link 4
    -
      K_v: {diagonal: [600, 600, 600, 800, 800, 800]}  # Eq. (13), SPD
      K_theta: {diagonal: [0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [0, -126.85286044406197, -1.184543364979486e-14, 0, 0, -317.1321511101549, 0, 0, 0]  # initial estimates, Eq. (14)
      theta_min: [-731.843425638819, -731.843425638819, -731.843425638819, -731.843425638819, -731.843425638819, -731.843425638819, -731.843425638819, -731.843425638819, -731.843425638819]  # projection bounds
      theta_max: [731.843425638819, 731.843425638819, 731.843425638819, 731.843425638819, 731.843425638819, 731.843425638819, 731.843425638819, 731.843425638819, 731.843425638819]
    # body 5: link 5
    -
      K_v: {diagonal: [600, 600, 600, 800, 800, 800]}  # Eq. (13), SPD
      K_theta: {diagonal: [0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [0, -4.336585179968804, 5.173437267812818e-16, 0, 0, -74.76870999946215, 0, 0, 0]  # initial estimates, Eq. (14)
      theta_min: [-500, -500, -500, -500, -500, -500, -500, -500, -500]  # projection bounds
      theta_max: [500, 500, 500, 500, 500, 500, 500, 500, 500]
    # body 6: link 6
    -
      K_v: {diagonal: [600, 600, 600, 800, 800, 800]}  # Eq. (13), SPD
      K_theta: {diagonal: [0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025, 0.025]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [0, 0, -30.390513419945133, 0, 0, -198.6308066663081, 0, 0, 0]  # initial estimates, Eq. (14)
      theta_min: [-500, -500, -500, -500, -500, -500, -500, -500, -500]  # projection bounds
      theta_max: [500, 500, 500, 500, 500, 500, 500, 500, 500]

# --- closed-loop inverse kinematics --------------------------------------------------
ik:
  mode: arm_only
  K_p: 20  # [1/s]
  K_o: 20  # [1/s]
  damping_max: 0.05  # largest DLS damping
  sigma_threshold: 0.05  # DLS active below this sigma_min
  K_vehicle_p: 1  # whole_system only [1/s]
  K_vehicle_o: 1  # whole_system only [1/s]
  max_error_p: 0.1  # CLIK feedback error clamp [m]; .inf = none
  max_error_o: 0.2  # on |eps| of the attitude error; .inf = none
  qdot_max: 2  # largest |qdot_d,i| [rad/s]; .inf = none
  qddot_max: 20  # largest |qddot_d,i| [rad/s^2]; .inf = none

# --- the task: a line from the initial end-effector pose, out and back ---------------
task:
  type: line
  displacement: [0, 0.35, 0]  # inertial [m]
  n_travels: 4
  travel_time: 4  # [s] each, quintic time law

# --- initial state ------------------------------------------------------------------
initial:
  p0_W: [0, 0, 0]  # [m]
  Q0: [1, 0, 0, 0]  # [eta, eps], unit
  nu0: [0, 0, 0, 0, 0, 0]  # body twist
  q: [0, -0.5, 0.5, 0, 0.8, 0]  # [rad]
  qdot: [0, 0, 0, 0, 0, 0]  # [rad/s]

# --- run -----------------------------------------------------------------------------
run:
  dt: 0.001  # control period [s], in [1e-5, 1]
  plant_substeps: 1  # plant RK4 steps per period
  duration: 60  # [s]
  mode: realtime  # uvms-rt default: realtime or lockstep

# --- thrusters (sim/thruster_loop.hpp): body frame x forward, z down [m, N, s] --
thrusters:
  layout:
    name: paper_test
    thrusters:
      -
        name: front_right_horizontal
        position: [1.56, 0.444, 0.255]  # [m]
        axis: [-0.7071067811865476, 0.7071067811865476, 0]  # direction of a positive thrust
        max_forward: 1500  # [N]
        max_reverse: 1200  # [N], magnitude
        dead_band: 0  # [N]
        time_constant: 0.05  # rotor lag [s]
      -
        name: front_left_horizontal
        position: [1.56, -0.444, 0.255]  # [m]
        axis: [-0.7071067811865476, -0.7071067811865476, 0]  # direction of a positive thrust
        max_forward: 1500  # [N]
        max_reverse: 1200  # [N], magnitude
        dead_band: 0  # [N]
        time_constant: 0.05  # rotor lag [s]
      -
        name: rear_right_horizontal
        position: [-1.56, 0.444, 0.255]  # [m]
        axis: [0.7071067811865476, 0.7071067811865476, 0]  # direction of a positive thrust
        max_forward: 1500  # [N]
        max_reverse: 1200  # [N], magnitude
        dead_band: 0  # [N]
        time_constant: 0.05  # rotor lag [s]
      -
        name: rear_left_horizontal
        position: [-1.56, -0.444, 0.255]  # [m]
        axis: [0.7071067811865476, -0.7071067811865476, 0]  # direction of a positive thrust
        max_forward: 1500  # [N]
        max_reverse: 1200  # [N], magnitude
        dead_band: 0  # [N]
        time_constant: 0.05  # rotor lag [s]
      -
        name: front_right_vertical
        position: [1.2, 0.872, 0]  # [m]
        axis: [0, 0, 1]  # direction of a positive thrust
        max_forward: 1500  # [N]
        max_reverse: 1200  # [N], magnitude
        dead_band: 0  # [N]
        time_constant: 0.05  # rotor lag [s]
      -
        name: front_left_vertical
        position: [1.2, -0.872, 0]  # [m]
        axis: [0, 0, 1]  # direction of a positive thrust
        max_forward: 1500  # [N]
        max_reverse: 1200  # [N], magnitude
        dead_band: 0  # [N]
        time_constant: 0.05  # rotor lag [s]
      -
        name: rear_right_vertical
        position: [-1.2, 0.872, 0]  # [m]
        axis: [0, 0, 1]  # direction of a positive thrust
        max_forward: 1500  # [N]
        max_reverse: 1200  # [N], magnitude
        dead_band: 0  # [N]
        time_constant: 0.05  # rotor lag [s]
      -
        name: rear_left_vertical
        position: [-1.2, -0.872, 0]  # [m]
        axis: [0, 0, 1]  # direction of a positive thrust
        max_forward: 1500  # [N]
        max_reverse: 1200  # [N], magnitude
        dead_band: 0  # [N]
        time_constant: 0.05  # rotor lag [s]
  allocator:
    dof_weights: [1, 1, 1, 10, 10, 10]  # W_v [force; moment]
    regularization: 1e-05  # eps
    max_iterations: 0  # <= 0: 3 N + 6
    warm_start: true
    limit_tolerance: 1e-06  # relative
  adaptation_follows_allocation: true  # limited DOFs count as saturation for Eq. (16)
  faults:
    -
      thruster: 4  # index 0..N-1
      time: 20  # [s]
      state: failed
      allocator_informed: true
