# vehicle.yaml — the paper's van (Yao, Wang and Sun, Tongji University):
# roof points C1..C6 in the roles of docs/METHOD.md §6 and its three LMS511.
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

scanners:
  - name: rear              # the paper's scanner 2, looking down at the road behind
    feature_id: "201"
    feature_xyz_m: [0, -0.063, 0]
    empirical_range:        # METHOD.md §7
      x_m: [2.49, 0.01]
      y_m: [0, 0.01]
      z_m: [-0.68, 0.01]
      alpha_deg: [358, 1]
      beta_deg: [360, 1]
      gamma_deg: [268, 1]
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
