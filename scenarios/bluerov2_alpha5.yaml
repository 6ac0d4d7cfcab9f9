# The second platform: a BlueROV2 Heavy carrying a Reach Alpha 5 (the named model
# bluerov2_alpha5, cpp/include/uvms/model/bluerov2_alpha5.hpp, where every number's source and
# every assumption is written), holding an end-effector line in a current. The same controller
# code as the paper's case study (scenarios/paper.yaml): 9 parameters per body, 45 in all,
# initial estimates 1.3 x the true restoring entries and 0 for the current ones.
# Run: `uvms run scenarios/bluerov2_alpha5.yaml --out DIR --figures`; the adaptation on/off
# table of the README: `uvms paper --scenario scenarios/bluerov2_alpha5.yaml --out DIR`.
#
# Written by uvms.dump_scenario() from the named model and the values below, then commented by
# hand; the plant equals uvms.parameters_by_name("bluerov2_alpha5") with the current set
# (tests/python/test_bluerov2_alpha5.py).
#
# Choices for this vehicle (ours; the reason for each is beside it below):
#  - current 0.25 m/s (0.15 north, 0.2 east): a moderate harbour current, about a quarter of the
#    speed the Heavy holds station against; its drag on the vehicle is about 10 N, a fifth of
#    what one T200 thruster gives, so the task is feasible with margin;
#  - the task: the end effector 0.15 m to starboard (inertial y) and back, twice (4 x 4 s,
#    quintic), then a hold to 40 s; orientation held. 0.15 m is 40 % of the Alpha 5's 0.4 m reach;
#  - the posture q0 = [pi, 1, 2, 1.5] rad: the arm forward and down, the end effector 0.33 m
#    ahead of and 0.08 m below the arm's base (0.52 m ahead of the vehicle's CoG), every joint
#    inside its range (RDML limits: 0..6.1, -3.5..3.5, 0..3.2, 0..3.2 rad); sigma_min of the
#    whole-system Jacobian 0.85;
#  - whole-system CLIK: four joints cannot hold a 6-D end-effector pose alone (the arm-only
#    Jacobian is 6 x 4), so the vehicle takes the rest, as on the real platform.
#
# uvms scenario (format 1): one closed-loop study, read by uvms-rt and by Python
# (uvms.load_scenario) through the same C++ loader, cpp/include/uvms/io/scenario.hpp.
# Conventions: NED inertial frame, twists [linear; angular], wrenches [force;
# moment], quaternions [eta, eps] scalar first, body 0 = vehicle, 1..n = links.
# A matrix is a list of rows or {diagonal: [...]}; .inf means no limit.
uvms_scenario: 1
name: bluerov2_alpha5

# --- the simulated system ---------------------------------------------------------
plant:
  name: bluerov2_alpha5
  environment:
    rho: 1000  # water density [kg/m^3]
    g: 9.82  # [m/s^2]
    current_W: [0.15, 0.2, 0]  # ocean current, inertial NED [m/s]: 0.25 m/s, see the header
  vehicle:  # body 0
    name: vehicle
    mass: 13.734  # [kg], > 0
    r_G: [0.0023440039318479685, -0.00012131061598951508, 0.002231348623853211]  # centre of gravity, body frame [m]
    I_G:  # inertia about the CoG [kg m^2], SPD
      - [0.26400169785905575, 0.00022247365792922677, -0.004140085123509174]
      - [0.00022247365792922677, 0.23869238808512058, 0.00021448722972477067]
      - [-0.004140085123509174, 0.00021448722972477067, 0.37476308597888264]
    volume: 0.014256  # displaced volume [m^3], > 0
    r_B: [0.010824845679012344, -3.303872053872054e-05, -0.012871071829405164]  # centre of buoyancy [m]
    M_A: {diagonal: [6.36, 7.12, 18.68, 0.189, 0.135, 0.222]}  # added mass about the origin, symmetric PSD
    damping:
      D_lin: {diagonal: [13.7, 0, 33, 0, 0.8, 0]}  # linear damping [N s/m, N m s]
      D_quad: [141, 217, 190, 1.19, 0.47, 1.5]  # diagonal quadratic damping
      drag_norm: 0  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
      r_D: [0, 0, 0]  # damping reference point [m]
  mount:  # arm base (DH frame 0) in the vehicle frame
    R: {diagonal: [1, 1, 1]}
    r: [0.19, 0, 0.131]  # [m]
  tool:  # end-effector frame in frame n
    R:
      - [6.123233995736766e-17, 1, 0]
      - [-1, 6.123233995736766e-17, 0]
      - [0, 0, 1]
    r: [0, 0, 0]  # [m]
  joints:  # standard DH: A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha) [m, rad]
    - {type: revolute, a: 0.02, alpha: 1.5707963267948966, d: 0.0462, theta: 3.141592653589793, friction: 0}
    - {type: revolute, a: 0.1507053084665567, alpha: 3.141592653589793, d: 0, theta: -1.3021582029078473, friction: 0}
    - {type: revolute, a: 0.02, alpha: -1.5707963267948966, d: 0, theta: -1.3021582029078473, friction: 0}
    - {type: revolute, a: 0, alpha: 1.5707963267948966, d: -0.18, theta: 1.5707963267948966, friction: 0}
  links:  # bodies 1..n, each in its DH frame
    -
      name: alpha_link1
      mass: 0.161  # [kg], > 0
      r_G: [-0.012254000000000001, -0.021161999999999997, -0.0001120000000000013]  # centre of gravity, body frame [m]
      I_G:  # inertia about the CoG [kg m^2], SPD
        - [0.00010946899999999999, -2.9828e-05, 8.079999999999982e-07]
        - [-2.9828e-05, 4.3987e-05, 5.439999999999951e-07]
        - [8.079999999999982e-07, 5.439999999999951e-07, 0.000122362]
      volume: 3.2e-05  # displaced volume [m^3], > 0
      r_B: [-0.018000000000000002, -0.015199999999999998, 0.003999999999999999]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [0.0502654824574367, 0, 0, 0, 0, 0.0008293804605477056]
        - [0, 0, 0, 0, 0, 0]
        - [0, 0, 0.0502654824574367, -0.0008293804605477056, 0.001005309649148734, 0]
        - [0, 0, -0.0008293804605477056, 2.038684192669537e-05, -1.658760921095411e-05, 0]
        - [0, 0, 0.001005309649148734, -1.6587609210954113e-05, 2.010619298297468e-05, 0]
        - [0.0008293804605477056, 0, 0, 0, 0, 2.038684192669537e-05]
      damping:
        D_lin: {diagonal: [0, 0, 0, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0.88, 0, 0.88, 1.76e-06, 0, 1.76e-06]  # diagonal quadratic damping
        drag_norm: 0  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [-0.02, -0.0165, 0]  # damping reference point [m]
    -
      name: alpha_link2
      mass: 0.38  # [kg], > 0
      r_G: [-0.07714230846655669, 9.099999999999991e-05, 0.000734]  # centre of gravity, body frame [m]
      I_G:  # inertia about the CoG [kg m^2], SPD
        - [8.2697e-05, -7.4836e-05, -1.8660000000000091e-06]
        - [-7.4836e-05, 0.0008471479999999999, -3.170000000000026e-07]
        - [-1.8660000000000091e-06, -3.170000000000026e-07, 0.0008684829999999999]
      volume: 0.000218  # displaced volume [m^3], > 0
      r_B: [-0.0747053084665567, -1.2246467991473531e-19, 0.001]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [0.013278958244028615, -0.04823581582143399, 0, 0, 0, 0.0036418040945182663]
        - [-0.04823581582143399, 0.17521660097135897, 0, 0, 0, -0.013228853373337601]
        - [0, 0, 0.1884955592153876, 0, 0.014231414720761764, 0]
        - [0, 0, 0, 2.4898046707553655e-05, -9.044215466518874e-05, 0]
        - [0, 0, 0.014231414720761764, -9.044215466518874e-05, 0.001403002938238811, 0]
        - [0.0036418040945182663, -0.013228853373337601, 0, 0, 0, 0.0013522076032158406]
      damping:
        D_lin: {diagonal: [0, 0, 0, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0, 3.3, 3.3, 0, 0.000348046875, 0.000348046875]  # diagonal quadratic damping
        drag_norm: 0  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [-0.0755, 0, 0]  # damping reference point [m]
    -
      name: alpha_link3
      mass: 0.142  # [kg], > 0
      r_G: [-0.008812, -0.00014800000000000102, -0.01666]  # centre of gravity, body frame [m]
      I_G:  # inertia about the CoG [kg m^2], SPD
        - [6.359599999999999e-05, -8.019999999999987e-07, 2.1363e-05]
        - [-8.019999999999987e-07, 7.5158e-05, 3.369999999999979e-07]
        - [2.1363e-05, 3.369999999999979e-07, 4.0651e-05]
      volume: 3.2e-05  # displaced volume [m^3], > 0
      r_B: [-0.018000000000000002, -0.029, -0.003999999999999998]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [0.0502654824574367, 0, 0, 0, -0.0008293804605477056, 0]
        - [0, 0.0502654824574367, 0, 0.0008293804605477056, 0, 0]
        - [0, 0, 0, 0, 0, 0]
        - [0, 0.0008293804605477056, 0, 2.038684192669537e-05, 0, 0]
        - [-0.0008293804605477056, 0, 0, 0, 2.038684192669537e-05, 0]
        - [0, 0, 0, 0, 0, 0]
      damping:
        D_lin: {diagonal: [0, 0, 0, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [0.88, 0.88, 0, 1.76e-06, 1.76e-06, 0]  # diagonal quadratic damping
        drag_norm: 0  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [0, 0, -0.0165]  # damping reference point [m]
    -
      name: alpha_link4
      mass: 0.355  # [kg], > 0
      r_G: [-3e-05, 0.079119, 0.0014820000000000048]  # centre of gravity, body frame [m]
      I_G:  # inertia about the CoG [kg m^2], SPD
        - [0.0006159210000000001, 7.916e-06, 6.70000000000005e-08]
        - [7.916e-06, 6.2574e-05, -4.2800000000003443e-07]
        - [6.70000000000005e-08, -4.2800000000003443e-07, 0.000625307]
      volume: 0.000134  # displaced volume [m^3], > 0
      r_B: [0, 0.08299999999999999, 5.082284216461515e-18]  # centre of buoyancy [m]
      M_A:  # added mass about the origin, symmetric PSD
        - [0.26823007675795096, 0, 0, 0, 0, -0.012717167061731486]
        - [0, 0, 0, 0, 0, 0]
        - [0, 0, 0.26823007675795096, 0.012717167061731486, 0, 0]
        - [0, 0, 0.012717167061731486, 0.001309361363743564, 0, 0]
        - [0, 0, 0, 0, 0, 0]
        - [-0.012717167061731486, 0, 0, 0, 0, 0.001309361363743564]
      damping:
        D_lin: {diagonal: [0, 0, 0, 0, 0, 0]}  # linear damping [N s/m, N m s]
        D_quad: [5.66, 0.5026548245743669, 5.66, 0.0006513359295039491, 0, 0.0006513359295039491]  # diagonal quadratic damping
        drag_norm: 0  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
        r_D: [0, 0.039335689045936394, 0]  # damping reference point [m]

# --- the controller's model (kinematics and feed-forward dynamics) -------------------
nominal:  # the plant's parameters, with this environment
  from_plant: true
  environment:
    rho: 1000  # water density [kg/m^3]
    g: 9.82  # [m/s^2]
    current_W: [0, 0, 0]  # ocean current, inertial NED [m/s]

# --- the modular adaptive controller, Eqs. (10)-(18) --------------------------------
controller:
  # Lambda_0 (Eq. (10)): position and attitude errors corrected in about 1 s and 0.7 s, the
  # scale of the vehicle's own surge time constant (M/D_lin = 20 kg / 13.7 N s/m = 1.5 s), so the
  # reference velocity stays within what the thrusters give (paper: 0.4, 0.6 for a 5.5 t AUV)
  lambda_p0: 1  # Eq. (10) [1/s]
  lambda_o0: 1.5  # Eq. (10) [1/s]
  # lambda_i: joint errors corrected in 0.5 s; at the CLIK's |qdot_d| <= 0.5 rad/s this keeps the
  # joint reference speeds near the Alpha's 0.5 rad/s (URDF limit)
  lambda: [2, 2, 2, 2]  # lambda_i, i = 1..n, Eq. (10) [1/s]
  feedforward: false  # add the nominal model's M nu_ref_dot + C nu_ref + D terms
  freeze_adaptation_when_saturated: false
  h0_max: [.inf, .inf, .inf, .inf, .inf, .inf]  # |h0| limits [N, N m]; commands are saturated to them
  tau_max: [.inf, .inf, .inf, .inf]  # |tau| limits [N m]
  bodies:  # n + 1 entries: the vehicle, then the links
    # body 0: vehicle. K_v,0: 150 N s/m on a 20-33 kg translational inertia (with added mass)
    # and 6 N m s on 0.4-0.6 kg m^2: velocity loops at 5-15 1/s, well under the 1 kHz rate;
    # K_v,0 Lambda_0 = 150 N/m, so the 10 N current alone would leave about 7 cm without
    # adaptation. K_theta,0 = I/250 (adaptation gain 250): measured on this task, I/20 gives
    # 28 mm RMS end-effector error during the motion, I/250 9.4 mm, I/1000 3.8 mm with the same
    # force peak; kept moderate because a faster law follows sensor noise (not simulated here)
    # as readily as the current.
    -
      K_v: {diagonal: [150, 150, 150, 6, 6, 6]}  # Eq. (13), SPD
      K_theta: {diagonal: [0.004, 0.004, 0.004, 0.004, 0.004, 0.004, 0.004, 0.004, 0.004]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [-1.5590662606999999, -0.015256391280000005, 2.733651775972, 0, 0, 6.663851999999986, 0, 0, 0]  # initial estimates, Eq. (14)
    # body 1: link 1. Links: K_v,i = 10 N s/m on 0.2-0.6 kg (with added mass): 17-50 1/s,
    # K dt <= 0.05 per period; 0.05 N m s on the rotations, set by the wrist roll, the lightest
    # axis (link 4 about its tube, 6.3e-5 kg m^2, no added inertia): K dt / I = 0.8 per 1 ms
    # period, a factor 2.5 under the discrete loop's limit of 2 (measured: 0.1 runs, 0.15
    # diverges in 53 periods). The paper's 600/800 are for 20-80 kg links. K_theta,i = I: the
    # arm's restoring parameters (0.01-3 N) settle within the 16 s of motion.
    -
      K_v: {diagonal: [10, 10, 10, 0.05, 0.05, 0.05]}  # Eq. (13), SPD
      K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [-0.017832748804000004, -0.037285426412, -0.0018642445120000024, 0, 0, -1.646814, 0, 0, 0]  # initial estimates, Eq. (14)
    # body 2: link 2
    -
      K_v: {diagonal: [10, 10, 10, 0.05, 0.05, 0.05]}  # Eq. (13), SPD
      K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [-0.16631953275721814, 0.0004414482799999999, 0.0007777047199999997, 0, 0, -2.068092, 0, 0, 0]  # initial estimates, Eq. (14)
    # body 3: link 3
    -
      K_v: {diagonal: [10, 10, 10, 0.05, 0.05, 0.05]}  # Eq. (13), SPD
      K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [-0.008620930863999999, 0.011578557744, -0.028566733520000002, 0, 0, -1.4042599999999998, 0, 0, 0]  # initial estimates, Eq. (14)
    # body 4: link 4
    -
      K_v: {diagonal: [10, 10, 10, 0.05, 0.05, 0.05]}  # Eq. (13), SPD
      K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]}  # Eq. (16) (the law uses its inverse), SPD
      adapt: true  # integrate Eq. (16)
      theta_hat0: [-0.0001359579, 0.21657831766999996, 0.006716320260000012, 0, 0, -2.8212859999999997, 0, 0, 0]  # initial estimates, Eq. (14)

# --- closed-loop inverse kinematics --------------------------------------------------
ik:
  mode: whole_system  # four joints cannot hold a 6-D pose alone; the vehicle takes the rest
  K_p: 20  # [1/s] (the paper's: the CLIK is kinematic, its gain is the vehicle's no more than the arm's)
  K_o: 20  # [1/s]
  damping_max: 0.05  # largest DLS damping
  sigma_threshold: 0.05  # DLS active below this sigma_min
  K_vehicle_p: 1  # whole_system only [1/s]
  K_vehicle_o: 1  # whole_system only [1/s]
  max_error_p: 0.1  # CLIK feedback error clamp [m]; .inf = none
  max_error_o: 0.2  # on |eps| of the attitude error; .inf = none
  qdot_max: 0.5  # largest |qdot_d,i| [rad/s]; .inf = none (the Alpha's 0.5 rad/s)
  qddot_max: 20  # largest |qddot_d,i| [rad/s^2]; .inf = none

# --- the task: a line from the initial end-effector pose, out and back ---------------
task:
  type: line
  displacement: [0, 0.15, 0]  # inertial [m]: 40 % of the arm's reach, to starboard
  n_travels: 4
  travel_time: 4  # [s] each, quintic time law

# --- initial state ------------------------------------------------------------------
initial:
  p0_W: [0, 0, 0]  # [m]
  Q0: [1, 0, 0, 0]  # [eta, eps], unit
  nu0: [0, 0, 0, 0, 0, 0]  # body twist
  q: [3.141592653589793, 1, 2, 1.5]  # [rad]: the arm forward and down, see the header
  qdot: [0, 0, 0, 0]  # [rad/s]

# --- run -----------------------------------------------------------------------------
run:
  dt: 0.001  # control period [s], in [1e-5, 1]
  plant_substeps: 1  # plant RK4 steps per period
  duration: 40  # [s]: 16 s of motion, 24 s of hold (the estimates settle within it)
  mode: realtime  # uvms-rt default: realtime or lockstep
