# The second platform (scenarios/bluerov2_alpha5.yaml: a BlueROV2 Heavy carrying a Reach Alpha 5
# in a 0.25 m/s current) pushed by its real thrusters instead of an ideal 6-DOF force: the
# controller's h0 (Eq. (18)) is allocated every control period to the Heavy's 8 T200 thrusters
# and the plant is pushed by the thruster model (sim/thruster_loop.hpp).
#
# The layout `bluerov2_heavy` (cpp/include/uvms/model/thrusters.hpp, bluerov2_heavy_thrusters()):
#  - positions from von Benzon, Sorensen, Uth, Ouerghi, Blanke, Pettersen, "An open-source
#    benchmark simulator: control of a BlueROV2 underwater robot", J. Mar. Sci. Eng. 10(12)
#    1898, 2022, doi:10.3390/jmse10121898 (horizontal thrusters at (+-0.156, +-0.111, 0.085) m,
#    vertical ones at (+-0.120, +-0.218, 0) m);
#  - axes and numbering from ArduSub's VECTORED_6DOF frame factors (ArduPilot
#    libraries/AP_Motors/AP_Motors6DOF.cpp);
#  - T200 limits at 16 V: 5.1 kgf forward / 4.1 kgf reverse = 50.0 N / 40.2 N (Blue Robotics,
#    T200 technical details); rotor time constant 0.02 s (the 63 % rise of von Benzon's
#    thruster model); no dead band.
# One gain changes (ours): the vehicle's rotational K_v,0 is 12 N m s instead of 6. The T200's
# 20 ms lag sits inside the vehicle's attitude loop, and with the adaptation gain of the base
# (K_theta,0 = I/250, chosen there for tracking) that loop is near its stability limit: for one
# rotational DOF with inertia J, lag tau, K_v, lambda_o and adaptation gain G the loop's
# characteristic polynomial tau J s^4 + J s^3 + K_v s^2 + (K_v lambda_o + G) s + G lambda_o
# needs K_v > tau (K_v lambda_o + G) (Routh), 6 > 0.02 (9 + 250) = 5.2 at the base's gains;
# measured, 6 N m s limit-cycles (86 % of the periods saturated, 59 mm error) and 12 N m s
# tracks as the ideal actuator does (tests/python/test_bluerov2_thrusters.py). lists replace
# in a base: the whole controller.bodies list is repeated, the links' entries unchanged.
# The allocator's defaults: attitude before translation (W_v = [1, 1, 1, 10, 10, 10]),
# eps = 1e-5. A DOF the allocator leaves short counts as saturated for the vehicle's Eq. (16)
# (adaptation_follows_allocation); the controller's freeze / slow options decide what that does
# (here neither is set: the law runs on).
#
# Run: `uvms run scenarios/bluerov2_alpha5_thrusters.yaml --out DIR`; its fault table (the
# saturated and failed-thruster rows): `uvms faults --scenario
# scenarios/bluerov2_alpha5_thrusters.yaml --out DIR`.
base: bluerov2_alpha5.yaml
name: bluerov2_alpha5_thrusters
thrusters:
  layout: bluerov2_heavy  # 8 T200, the sources above
  allocator:
    dof_weights: [1, 1, 1, 10, 10, 10]  # W_v [force; moment]: attitude before translation
    regularization: 1.0e-05  # eps
  adaptation_follows_allocation: true  # limited DOFs count as saturation for Eq. (16)
controller:
  bodies:  # the base's, but K_v,0's rotational entries 12 (see the header)
    - K_v: {diagonal: [150, 150, 150, 12, 12, 12]}
      K_theta: {diagonal: [0.004, 0.004, 0.004, 0.004, 0.004, 0.004, 0.004, 0.004, 0.004]}
      adapt: true
      theta_hat0: [-1.5590662606999999, -0.015256391280000005, 2.733651775972, 0, 0, 6.663851999999986, 0, 0, 0]
    - K_v: {diagonal: [10, 10, 10, 0.05, 0.05, 0.05]}
      K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]}
      adapt: true
      theta_hat0: [-0.017832748804000004, -0.037285426412, -0.0018642445120000024, 0, 0, -1.646814, 0, 0, 0]
    - K_v: {diagonal: [10, 10, 10, 0.05, 0.05, 0.05]}
      K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]}
      adapt: true
      theta_hat0: [-0.16631953275721814, 0.0004414482799999999, 0.0007777047199999997, 0, 0, -2.068092, 0, 0, 0]
    - K_v: {diagonal: [10, 10, 10, 0.05, 0.05, 0.05]}
      K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]}
      adapt: true
      theta_hat0: [-0.008620930863999999, 0.011578557744, -0.028566733520000002, 0, 0, -1.4042599999999998, 0, 0, 0]
    - K_v: {diagonal: [10, 10, 10, 0.05, 0.05, 0.05]}
      K_theta: {diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]}
      adapt: true
      theta_hat0: [-0.0001359579, 0.21657831766999996, 0.006716320260000012, 0, 0, -2.8212859999999997, 0, 0, 0]
