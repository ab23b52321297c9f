# tests/data/scenes/shared_a.yaml — one of two scenes of the same parked van
# for the shared-surface part of `lmscal ground` (docs/cloud.md): same
# ground, same two walls, one scanner each (shared_a, shared_b).
# Scanner a sits on the roof 1.0 m behind the origin, its plane tilted 30° backwards (as ground_rear's): it cuts the ground across the van 2.2 m behind the origin and each wall in a line rising towards the front.
# Two building walls stand obliquely beside the van (a corner): wall_left
# through (0, 4, 0) facing the van at 60° from its Y axis, wall_right
# through (0, -5, 0) at 45°; the beams meet them obliquely, so that a
# heading error of either scanner moves its wall lines off the other's.
# Vehicle frame (docs/method.md §2): X to the rear, Z up, origin on the roof
# platform; metres and degrees.  The ground is 2.4 m below the origin and
# tilted 0.26° as in the ground_*.yaml scenes.  Used by
# tests/e2e/test_cloud_surfaces.sh.
scanner:
  name: a
  pose: [1.0, 0.0, -0.3, 30.0, 0.0, 270.0]
  frequency_hz: 25
  resolution_deg: 0.1667
  start_deg: -5
  stop_deg: 185
  echoes: 1
  rssi: 8
  sigma_r_m: 0.007                 # LMS511 HR statistical error, 1 sigma
  max_range_m: 40
  serial_number: 18110560
  first_scan_counter: 1000
planes:
  - name: ground
    point: [0.0, 0.0, -2.4]
    normal: [0.004, -0.002, 1.0]
  - name: wall_left
    point: [0.0, 4.0, 0.0]
    normal: [0.866025, -0.5, 0.0]
  - name: wall_right
    point: [0.0, -5.0, 0.0]
    normal: [0.707107, 0.707107, 0.0]
