# tests/data/system/vehicle.yaml — the van of the system tests: the roof of
# etc/demo/scene.yaml, its rear scanner and two roof-side scanners
# (tests/data/system/{rear,left,right}.yaml).  Empirical ranges are windows of
# 2 cm and 1° around the scenes' mounting, so a swapped scanner is caught.
edge_a: [C2, C1]
edge_b: [C4, C5]
front_antenna: C3
rear_antenna: C6
antenna_height_m: 0.317
heading: platform

sphere:
  radius_m: 0.075

precision:
  ts_sigma_m: 0.001
  sphere_sigma_floor_m: 0.0005
  feature_sigma_m: 0.001
  covariance: a_priori

scanners:
  - name: rear
    feature_id: "201"
    feature_xyz_m: [0, -0.063, 0]
    empirical_range:
      x_m: [2.49, 0.02]
      y_m: [0, 0.02]
      z_m: [-0.68, 0.02]
      alpha_deg: [358.4, 1]
      beta_deg: [0.5, 1]
      gamma_deg: [268.8, 1]
  - name: left
    feature_id: "101"
    feature_xyz_m: [0, -0.063, 0]
    empirical_range:
      x_m: [1.0, 0.02]
      y_m: [-0.7, 0.02]
      z_m: [0.1, 0.02]
      alpha_deg: [0, 1]
      beta_deg: [30, 1]
      gamma_deg: [90, 1]
  - name: right
    feature_id: "301"
    feature_xyz_m: [0, -0.063, 0]
    empirical_range:
      x_m: [1.0, 0.02]
      y_m: [0.7, 0.02]
      z_m: [0.1, 0.02]
      alpha_deg: [0, 1]
      beta_deg: [330, 1]
      gamma_deg: [90, 1]
