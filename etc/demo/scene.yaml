# etc/demo/scene.yaml — the demo scene of lms511-sim: the paper's van with its
# rear LMS511 (docs/method.md §9, scanner 2), three spheres placed one after the
# other in the scan plane, the road below and a wall beside the van.
# Run: lms511-sim --scene etc/demo/scene.yaml --port 0 --speed 4
#
# Frames (docs/method.md §2): vehicle frame origin at the foot of the front
# antenna's axis on the roof platform, X to the rear, Z up; all coordinates
# below are vehicle-frame metres unless a key says otherwise.  The full schema
# is documented at the top of sim/sim_scene.c; the keys are:
#   scanner: name, pose [x,y,z,alpha,beta,gamma] (scanner -> vehicle,
#     p_vehicle = t + R3(γ)R2(β)R1(α) p_scanner), frequency_hz, resolution_deg,
#     start_deg, stop_deg, echoes 1..5, rssi none|8|16, sigma_r_m, range_scale,
#     range_bias_m, dropout_p, max_range_m, serial_number, device_number,
#     first_telegram_counter, first_scan_counter, first_tick_us, tx_delay_us,
#     tx_jitter_us
#   spheres: [{id, centre_m, radius_m, appear_s, leave_s}]   (scene seconds)
#   planes:  [{name, point, normal, transmit}]  poles: [{name, base, radius_m, height_m}]
#   roof: C1..C6, antenna_height_m        total_station: vehicle_to_ts, sigma_m,
#     and for --survey-raw setups, instrument_height_m, faces, rounds, sigma_hz_arcsec,
#     sigma_v_arcsec, sigma_d_mm, sigma_d_ppm, centring_mm, collimation_arcsec,
#     tilting_axis_arcsec, vertical_index_arcsec (defaults: two set-ups, 1.6 m, 2 faces,
#     1 round, 1", 1", 1 mm + 1.5 ppm, no centring, no instrument errors)
#   feature: id, point_scanner_m

scanner:
  name: rear
  # The extrinsics of docs/method.md §9 ("heading: platform", rigid fit).
  pose: [2.4884, 0.0000, -0.6819, 358.4226, 0.5101, 268.7934]
  frequency_hz: 25
  resolution_deg: 0.1667
  start_deg: -5
  stop_deg: 185
  echoes: 1
  rssi: 8
  sigma_r_m: 0.007                 # LMS511 HR statistical error, 1 sigma
  spot_mrad: 5                     # beam divergence: mixed pixels at arc ends
  serial_number: 18110550
  device_number: 1
  first_telegram_counter: 54098    # like the REC-0302 recording
  first_scan_counter: 54484
  first_tick_us: 4101310801        # about 3 min before the 2^32 µs tick wrap

# Sphere centres: scanner-frame positions (-1.65, +0.033, -0.78),
# (1.54, +0.029, -0.84), (2.24, +0.021, -0.85) (S = 33, 29, 21 mm on the
# +y side, as in the paper's table) carried into the vehicle frame with the
# pose above.  Ids follow the paper's point numbers.
spheres:
  - id: "202"
    centre_m: [2.468647, -1.643754, -1.475432]
    radius_m: 0.075
    appear_s: 0
    leave_s: 12
  - id: "203"
    centre_m: [2.403727, 1.546037, -1.507012]
    radius_m: 0.075
    appear_s: 14
    leave_s: 26
  - id: "204"
    centre_m: [2.396696, 2.245975, -1.510999]
    radius_m: 0.075
    appear_s: 28
    leave_s: 40

planes:
  # The road, horizontal in the TS frame: its normal in the vehicle frame is
  # the third row of R(vehicle_to_ts).  About 0.15 m below the sphere
  # bottoms (the spheres stand on stands).
  - name: road
    point: [2.45, 0.0, -1.74]
    normal: [0.027395, 0.007254, 0.999598]
  # A building wall beside the van, beyond sphere 204.
  - name: wall
    point: [0.0, 6.0, 0.0]
    normal: [0.0, -1.0, 0.0]

poles:
  # A sign post crossing the scan plane: a round target that is not a sphere.
  - name: post
    base: [2.46, -3.2, -1.74]
    radius_m: 0.04
    height_m: 2.5

roof:
  # Platform corners at z = 0: edge a = C2 -> C1 and edge b = C4 -> C5 run
  # front -> rear, b on the +Y side of a (docs/method.md §6); C3 the front
  # antenna mark, C6 the rear antenna on the X axis, lower than the front one.
  C1: [0.950, -0.500, 0.000]
  C2: [-0.030, -0.490, 0.000]
  C3: [0.000, 0.000, 0.317]
  C4: [-0.015, 0.480, 0.000]
  C5: [0.970, 0.470, 0.000]
  C6: [2.235, 0.000, -0.260]
  antenna_height_m: 0.317

total_station:
  # The van as the paper's TS saw it (docs/method.md §9, "heading: platform").
  vehicle_to_ts: [1.6987, 1.3792, 0.0001, 359.5842, 1.5698, 0.4917]
  sigma_m: 0.001

feature:
  id: "201"
  point_scanner_m: [0.0, -0.063, 0.0]
