# The second platform of scenarios/bluerov2_alpha5.yaml with its arm read from the Reach Alpha 5's
# URDF (robots/alpha5/alpha5.urdf) and hydrodynamics file (robots/alpha5/alpha5_hydrodynamics.yaml,
# the named model's link hydrodynamics, written by robots/alpha5/make_alpha5_urdf.py): the same
# model as the named one, bluerov2_alpha5 (cpp/include/uvms/model/bluerov2_alpha5.hpp), through
# the URDF path, and the same study (everything else comes from the base file).
# tests/python/test_urdf.py checks that both give the same ChainParameters to 1e-12 and the same
# closed-loop run to 1e-9.
# Run: `uvms run scenarios/bluerov2_alpha5_urdf.yaml --out DIR --figures`.
uvms_scenario: 1
base: bluerov2_alpha5.yaml
name: bluerov2_alpha5_urdf

plant:
  # the BlueROV2 Heavy alone (von Benzon Table A1) with the trim float's volume (0.699 L at
  # (0.19, 0, -0.10) m, the wet weight of the housing and links 1-4); the arm's housing,
  # m3_inline_link, is folded into it from the URDF (base_links: fold), as the named model does
  vehicle:
    mass: 13.5  # [kg]
    r_G: [0, 0, 0]  # [m]
    I_G: {diagonal: [0.26, 0.23, 0.37]}  # [kg m^2]
    volume: 0.014099  # 0.0134 + 0.000699 [m^3]
    r_B: [0.00941981700829846, 0, -0.01446201858287822]  # [m]
  arm:  # replaces the base file's mount, joints, links and tool
    urdf: robots/alpha5/alpha5.urdf
    base_link: m3_inline_link  # the housing: DH frame 0
    tip_link: alpha5_tcp  # the data sheet's tool frame
    hydrodynamics: robots/alpha5/alpha5_hydrodynamics.yaml
    beyond_tip: ignore  # the jaw mechanism: massless (the jaws are in m1_link's inertial)
    base_links: fold
    # the housing in the vehicle's FLU frame: 0.19 m forward, 0.131 m below the CoG, rolled by
    # pi (z down), i.e. the named model's mount (0.19, 0, 0.131) m NED with the NED axes
    mount: {xyz: [0.19, 0, -0.131], rpy: [3.141592653589793, 0, 0]}
