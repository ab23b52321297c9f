# tests/data/scenes/shared_b.yaml — one of two scenes of the same parked van
# for the shared-surface part of `lmscal ground` (docs/cloud.md): same
# ground, same two walls, one scanner each (shared_a, shared_b).
# Scanner b sits 1.0 m behind a, its plane tilted 30° forwards: it cuts the ground 0.8 m behind the origin and each wall in a line rising towards the rear, so a's and b's lines cross on each wall about 1.2 m above the ground (at 78-82°).
# Two building walls stand obliquely beside the van (a corner): wall_left
# through (0, 4, 0) facing the van at 60° from its Y axis, wall_right
# through (0, -5, 0) at 45°; the beams meet them obliquely, so that a
# heading error of either scanner moves its wall lines off the other's.
# Vehicle frame (docs/method.md §2): X to the rear, Z up, origin on the roof
# platform; metres and degrees.  The ground is 2.4 m below the origin and
# tilted 0.26° as in the ground_*.yaml scenes.  Used by
# tests/e2e/test_cloud_surfaces.sh.
scanner:
  name: b
  pose: [2.0, 0.0, -0.3, 330.0, 0.0, 270.0]
  frequency_hz: 25
  resolution_deg: 0.1667
  start_deg: -5
  stop_deg: 185
  echoes: 1
  rssi: 8
  sigma_r_m: 0.007                 # LMS511 HR statistical error, 1 sigma
  max_range_m: 40
  serial_number: 18110561
  first_scan_counter: 2000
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
