# etc/demo/vehicle.yaml — the van of the demo scene (etc/demo/scene.yaml):
# the same roof point roles as the paper's van, its rear scanner only.
# The demo uses the exact heading ("platform", METHOD.md §6), which the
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

scanners:
  - name: rear
    feature_id: "201"
    feature_xyz_m: [0, -0.063, 0]
    empirical_range:            # METHOD.md §7
      x_m: [2.49, 0.01]
      y_m: [0, 0.01]
      z_m: [-0.68, 0.01]
      alpha_deg: [358, 1]
      beta_deg: [360, 1]
      gamma_deg: [268, 1]
