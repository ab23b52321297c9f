# tests/data/scenes/one_sphere.yaml — noiseless scene for exact-geometry tests:
# the scanner frame is the vehicle frame (pose zero), one sphere R = 0.075 m
# whose centre lies S = 0.030 m on the +y side of the scan plane, 3 m in front
# of the scanner (the 90° beam is −z), and the ground 2 m further down.  Two
# echoes: behind the sphere the second echo is the ground.
scanner:
  name: rear
  pose: [0, 0, 0, 0, 0, 0]
  frequency_hz: 25
  resolution_deg: 0.1667
  echoes: 2
  rssi: 8
  sigma_r_m: 0
  first_telegram_counter: 65530     # wraps after 6 telegrams
  first_scan_counter: 100
  first_tick_us: 4294900000         # wraps after 2 scans
spheres:
  - id: S1
    centre_m: [0.4, 0.030, -3.0]
    radius_m: 0.075
planes:
  - name: ground
    point: [0, 0, -5.0]
    normal: [0, 0, 1]
roof:
  C1: [1.0, -0.5, 0.0]
  C2: [0.0, -0.5, 0.0]
  C3: [0.0, 0.0, 0.317]
  C4: [0.0, 0.5, 0.0]
  C5: [1.0, 0.5, 0.0]
  C6: [2.0, 0.0, -0.2]
  antenna_height_m: 0.317
total_station:
  vehicle_to_ts: [10.0, 20.0, 1.5, 1.0, 2.0, 30.0]
  sigma_m: 0
