# tests/data/scenes/flat_ground.yaml — the scanner 2 m above an infinite flat
# ground, scan plane vertical, noiseless: beam θ meets the ground at
# r = 2 / sin θ; beams at or above the horizon, and those farther than a
# uint16 in mm can carry (65.535 m: θ < 1.75° or > 178.25°), give DIST 0.
# 0.5° at 50 Hz, 16-bit RSSI.
scanner:
  name: rear
  pose: [0, 0, 0, 0, 0, 0]
  frequency_hz: 50
  resolution_deg: 0.5
  rssi: 16
  sigma_r_m: 0
planes:
  - name: ground
    point: [0, 0, -2.0]
    normal: [0, 0, 1]
