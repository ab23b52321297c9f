# tests/data/system/right.yaml — the right roof scanner of the three-scanner
# system test: the mirror image of tests/data/system/left.yaml across the
# vehicle's X-Z plane (pose [1.0, 0.7, 0.1, 0, 330, 90]); spheres on the
# NEGATIVE side of the scan plane at scanner-frame centres
# (−0.5, −0.030, −2.2), (−2.0, −0.025, −2.8), (−3.0, −0.040, −2.0).
scanner:
  name: right
  pose: [1.0, 0.7, 0.1, 0, 330, 90]
  frequency_hz: 25
  resolution_deg: 0.1667
  sigma_r_m: 0.007
  rssi: 8
spheres:
  - id: "302"
    centre_m: [0.970, 2.233013, -1.555256]
    appear_s: 0
    leave_s: 10
  - id: "303"
    centre_m: [0.975, 3.832051, -1.324871]
    appear_s: 12
    leave_s: 22
  - id: "304"
    centre_m: [0.960, 4.298076, -0.132051]
    appear_s: 24
    leave_s: 34
planes:
  - name: road
    point: [0, 0, -2.3]
    normal: [0, 0, 1]
roof:
  C1: [0.950, -0.500, 0.000]
  C2: [-0.030, -0.490, 0.000]
  C3: [0.000, 0.000, 0.317]
  C4: [-0.015, 0.480, 0.000]
  C5: [0.970, 0.470, 0.000]
  C6: [2.235, 0.000, -0.260]
  antenna_height_m: 0.317
total_station:
  vehicle_to_ts: [1.6987, 1.3792, 0.0001, 359.5842, 1.5698, 0.4917]
  sigma_m: 0.001
feature:
  id: "301"
