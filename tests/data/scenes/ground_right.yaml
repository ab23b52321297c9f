# tests/data/scenes/ground_right.yaml — one of three scenes of the same parked
# van for the ground consistency check (lmscal ground, docs/cloud.md): same
# vehicle, same ground and wall, one scanner each (ground_rear, ground_left,
# ground_right).  The right scanner sits on the -Y roof edge, mirror image of the left one: it cuts the ground obliquely on the other side.
# Vehicle frame (docs/method.md §2): X to the rear, Z up, origin on the roof
# platform; metres and degrees.  The ground is 2.4 m below the origin and
# tilted 0.26° in the vehicle frame (the van is not level), so a check that
# assumed the vehicle's Z to be the ground normal would fail.  The same
# poses are used by tests/unit/test_solver_ground.cpp.
scanner:
  name: right
  pose: [1.0, -0.9, 0.2, 20.0, 0.0, 315.0]
  frequency_hz: 25
  resolution_deg: 0.1667
  start_deg: -5
  stop_deg: 185
  echoes: 1
  rssi: 8
  sigma_r_m: 0.007                 # LMS511 HR statistical error, 1 sigma
  max_range_m: 40
  serial_number: 18110552
  first_scan_counter: 100
planes:
  - name: ground
    point: [0.0, 0.0, -2.4]
    normal: [0.004, -0.002, 1.0]
  # A building wall on the +Y side, 8 m from the van's axis.
  - name: wall
    point: [0.0, 8.0, 0.0]
    normal: [0.0, -1.0, 0.0]
