# vehicle.yaml — the paper's van (Yao, Wang and Sun, Tongji University):
# roof points C1..C6 in the roles of docs/method.md §6 and its three LMS511.
# Read by `lmscal solve --vehicle`; the keys are described in solver/vehicle.hpp.

edge_a: [C2, C1]          # long platform edge, front -> rear
edge_b: [C4, C5]          # the other long edge, on the +Y side of a
front_antenna: C3
rear_antenna: C6
antenna_height_m: 0.317   # antenna mark C3 above the platform origin
heading: horizontal       # the paper's own computation, so its tables are reproduced

sphere:
  radius_m: 0.075

precision:
  ts_sigma_m: 0.002             # total-station point, per axis
  sphere_sigma_floor_m: 0.001   # a logged sphere centre is never trusted beyond this
  points_sigma_m: 0.005         # --points (the paper's table: one-line centres, 5-9 mm)
  feature_sigma_m: 0.001        # feature point on the housing, mechanical tolerance
  covariance: a_priori          # honest sigmas at tiny redundancy; a_posteriori scales by sigma0^2
  min_spread_m: 0.05
  match_tolerance_m: 0.015

# The roof as the paper's survey gives it (C2-C1 and C4-C5 the long edges,
# C3/C6 the antenna marks above the plane of the four corners), checked on
# every solve.  2 mm TS noise moves a length by under 3 mm and a corner angle
# by about 0.2 degrees; the tolerances are several times that.
roof_geometry:
  edge_a_m: 0.9845
  edge_b_m: 0.9866
  front_width_m: 0.9785
  rear_width_m: 0.9787
  antenna_above_corners_m: [0.268, -0.308]   # C3 (front), C6 (rear)
  tolerance_m: 0.01
  right_angle_tolerance_deg: 1

scanners:
  - name: rear              # the paper's scanner 2, looking down at the road behind
    feature_id: "201"
    feature_xyz_m: [0, -0.063, 0]
    # Centred on this method's result for the paper's data (heading:
    # horizontal, docs/method.md §9).  The paper's window (x 2.49 +- 0.01 m,
    # gamma 268 +- 1 deg) is narrower than the method's own repeatability at
    # the stated precisions (sigma about 6 / 4 / 6 mm, 0.46 / 0.15 / 0.13 deg
    # with --points at 5 mm) and flagged a third of correct simulated
    # calibrations.  These hold about 5 sigma; tests/unit/test_solver_checks.cpp
    # checks that no simulated calibration within its own 3 sigma of the truth
    # is flagged.  Once the store holds 10 accepted versions solved against
    # this window, the window comes from their history (docs/store.md).
    empirical_range:
      x_m: [2.488, 0.03]
      y_m: [-0.005, 0.025]
      z_m: [-0.682, 0.03]
      alpha_deg: [358.42, 2.5]
      beta_deg: [0.51, 1]
      gamma_deg: [268.90, 1]
  # The paper prints no empirical range for the side scanners.  These windows
  # are this project's choice, deliberately wide: centred on the side
  # mountings of the project's simulated van (tests/data/system: 1 m behind
  # the front antenna, 0.7 m to each side, the scan plane across the van,
  # the beam fan tilted 30 degrees outwards) with half a metre and 45 degrees
  # either way.  They catch a swapped scanner name or a survey of the wrong
  # scanner, not a millimetre drift; narrow them to the van's measured values
  # once a few calibrations exist.
  - name: left              # scanner 1
    feature_id: "101"
    feature_xyz_m: [0, -0.063, 0]
    empirical_range:
      x_m: [1.0, 0.5]
      y_m: [-0.7, 0.5]
      z_m: [0.1, 0.5]
      alpha_deg: [0, 45]
      beta_deg: [30, 45]
      gamma_deg: [90, 45]
  - name: right             # scanner 3
    feature_id: "301"
    feature_xyz_m: [0, -0.063, 0]
    empirical_range:
      x_m: [1.0, 0.5]
      y_m: [0.7, 0.5]
      z_m: [0.1, 0.5]
      alpha_deg: [0, 45]
      beta_deg: [330, 45]
      gamma_deg: [90, 45]
