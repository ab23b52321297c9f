# tests/data/scenes/three_spheres.yaml — the scene the daemon scripts and
# benchmarks share: one rear scanner whose frame is the vehicle frame (pose
# zero), 25 Hz at 0.1667°, three spheres R = 0.075 m 2 to 3 m in front of it
# (the 90° beam is −z), each 20 to 40 mm on the +y side of the scan plane
# (a good placement: docs/method.md §4), and the ground 4 m down.  Scripts take it
# through scene() of tests/e2e/lib.sh, which drops or extends single lines
# (a sphere that leaves, no ground, RSSI on), so keep one sphere per line.
scanner:
  name: rear
  pose: [0, 0, 0, 0, 0, 0]
  frequency_hz: 25
  resolution_deg: 0.1667
spheres:
  - {id: S1, centre_m: [-1.5, 0.03, -2.5], radius_m: 0.075}
  - {id: S2, centre_m: [0.0, 0.04, -3.0], radius_m: 0.075}
  - {id: S3, centre_m: [1.5, 0.02, -2.0], radius_m: 0.075}
planes:
  - {name: ground, point: [0, 0, -4], normal: [0, 0, 1]}
