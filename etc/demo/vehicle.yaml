# etc/demo/vehicle.yaml — the van of the demo scene (etc/demo/scene.yaml):
# the same roof point roles as the paper's van, its rear scanner only.
# The demo uses the exact heading ("platform", docs/method.md §6), which the
# simulated scene is built with.

edge_a: [C2, C1]
edge_b: [C4, C5]
front_antenna: C3
rear_antenna: C6
antenna_height_m: 0.317
heading: platform

sphere:
  radius_m: 0.075

precision:
  ts_sigma_m: 0.001             # the scene's total-station noise
  sphere_sigma_floor_m: 0.0005
  feature_sigma_m: 0.001
  covariance: a_priori

# The total station of the raw survey (the demo's second solve, docs/method.md
# §5): one reading's precision as the data sheet states it, and the target's
# centring on its tribrach.  Used only for raw readings.
instrument:
  sigma_hz_arcsec: 1
  sigma_v_arcsec: 1
  sigma_d_mm: 1
  sigma_d_ppm: 1.5
  centring_mm: 0.5

# The scene's roof (etc/demo/scene.yaml, vehicle frame): edges, widths and
# the antenna marks above the corners' plane, checked on every solve.
roof_geometry:
  edge_a_m: 0.9801
  edge_b_m: 0.9851
  front_width_m: 0.9701
  rear_width_m: 0.9702
  antenna_above_corners_m: [0.317, -0.26]
  tolerance_m: 0.01
  right_angle_tolerance_deg: 1.5   # the scene's platform is up to 0.6 degrees off square

scanners:
  - name: rear
    feature_id: "201"
    feature_xyz_m: [0, -0.063, 0]
    # Centred on the scene's mounting (etc/demo/scene.yaml), about 5 sigma
    # of the demo's calibration wide; the store's history takes over after
    # 10 accepted versions (docs/store.md).
    empirical_range:
      x_m: [2.488, 0.015]
      y_m: [0, 0.015]
      z_m: [-0.682, 0.015]
      alpha_deg: [358.42, 1]
      beta_deg: [0.51, 1]
      gamma_deg: [268.79, 1]
