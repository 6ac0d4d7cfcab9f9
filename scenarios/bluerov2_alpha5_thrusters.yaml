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
