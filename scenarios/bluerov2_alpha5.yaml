# The second platform: a BlueROV2 Heavy carrying a Reach Alpha 5, holding an end-effector line
# in a current. The arm is read from its URDF (robots/alpha5/alpha5.urdf) and hydrodynamics file
# (robots/alpha5/alpha5_hydrodynamics.yaml, keyed by link name), the vehicle from von Benzon
# Table A1: the same model as the named one, uvms.model("bluerov2_alpha5")
# (cpp/include/uvms/model/bluerov2_alpha5.hpp, where every number's source and every assumption
# is written); tests/python/test_urdf.py checks that both give the same ChainParameters to 1e-12
# and the same closed-loop run to 1e-9. The same controller code as the paper's case study
# (scenarios/paper.yaml): 9 parameters per body, 45 in all, initial estimates 1.3 x the true
# restoring entries and 0 for the current ones.
# Run: `uvms run scenarios/bluerov2_alpha5.yaml --out DIR --figures`; the adaptation on/off
# table of the README: `uvms paper --scenario scenarios/bluerov2_alpha5.yaml --out DIR`.
#
# Written by uvms.dump_scenario() from the named model and the values below, then commented by
# hand, with the plant's mount, joints, links and tool replaced by the `arm:` entry.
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
  # the BlueROV2 Heavy alone (von Benzon Table A1) with the trim float's volume (0.699 L at
  # (0.19, 0, -0.10) m, the wet weight of the housing and links 1-4); the arm's housing,
  # m3_inline_link, is folded into it from the URDF (base_links: fold), as the named model does
  vehicle:  # body 0
    name: vehicle
    mass: 13.5  # [kg], > 0
    r_G: [0, 0, 0]  # centre of gravity, body frame [m]
    I_G: {diagonal: [0.26, 0.23, 0.37]}  # inertia about the CoG [kg m^2], SPD
    volume: 0.014099  # displaced volume [m^3], > 0: 0.0134 + 0.000699
    r_B: [0.00941981700829846, 0, -0.01446201858287822]  # centre of buoyancy [m]
    M_A: {diagonal: [6.36, 7.12, 18.68, 0.189, 0.135, 0.222]}  # added mass about the origin, symmetric PSD
    damping:
      D_lin: {diagonal: [13.7, 0, 33, 0, 0.8, 0]}  # linear damping [N s/m, N m s]
      D_quad: [141, 217, 190, 1.19, 0.47, 1.5]  # diagonal quadratic damping
      drag_norm: 0  # isotropic drag 1/2 rho C_D A [N s^2/m^2]
      r_D: [0, 0, 0]  # damping reference point [m]
  arm:  # bodies 1..n: the chain between base_link and tip_link, converted to standard DH
    urdf: robots/alpha5/alpha5.urdf
    base_link: m3_inline_link  # the housing: DH frame 0
    tip_link: alpha5_tcp  # the data sheet's tool frame
    hydrodynamics: robots/alpha5/alpha5_hydrodynamics.yaml  # per link, keyed by link name
    beyond_tip: ignore  # the jaw mechanism: massless (the jaws are in m1_link's inertial)
    base_links: fold
    # the housing in the vehicle's FLU frame: 0.19 m forward, 0.131 m below the CoG, rolled by
    # pi (z down), i.e. the named model's mount (0.19, 0, 0.131) m NED with the NED axes
    mount: {xyz: [0.19, 0, -0.131], rpy: [3.141592653589793, 0, 0]}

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
