# tests/data/scenes/clutter_room.yaml — a room as a van's scanner sees it in a
# workshop: the scan plane horizontal 0.4 m above the floor (pose α = 90°: the
# scanner's x-z plane is the vehicle's x-y plane, the scanner's +y side is
# below the plane), walls with ends and a corner, a door frame, chair and
# table legs, a round column, two people walking to and fro, and four
# reference spheres put on stands 2 s after the stream starts: two free, one
# in front of the chair legs, one 5 cm in front of the back wall beside
# the door frame.  Every arc but the spheres' is a false lock if it locks.
scanner:
  name: rear
  pose: [0, 0, 0.4, 90, 0, 0]
  frequency_hz: 25
  resolution_deg: 0.1667
  sigma_r_m: 0.007
  spot_mrad: 5
spheres:
  - {id: S1, centre_m: [-0.8, -1.6, 0.37], radius_m: 0.075, appear_s: 2}
  - {id: S2, centre_m: [1.2, -1.8, 0.36], radius_m: 0.075, appear_s: 2}
  - {id: S3, centre_m: [-1.5, -2.2, 0.38], radius_m: 0.075, appear_s: 2}
  - {id: S4, centre_m: [-0.9, -3.481, 0.37], radius_m: 0.075, appear_s: 2}
walls:
  - {name: back-left, from: [-3.5, -3.6, 0], to: [-0.45, -3.6, 0], height_m: 2.5}
  - {name: back-right, from: [0.45, -3.6, 0], to: [3.5, -3.6, 0], height_m: 2.5}
  - {name: corridor, from: [-2.0, -5.0, 0], to: [2.0, -5.0, 0], height_m: 2.5}
  - {name: left, from: [-3.5, -3.6, 0], to: [-3.5, -0.5, 0], height_m: 2.5}
  - {name: partition, from: [2.0, -1.0, 0], to: [2.0, -3.0, 0], height_m: 1.2}
poles:
  - {name: door-frame-left, base: [-0.47, -3.6, 0], radius_m: 0.04, height_m: 2.1}
  - {name: door-frame-right, base: [0.47, -3.6, 0], radius_m: 0.04, height_m: 2.1}
  - {name: chair-1, base: [-1.7, -2.6, 0], radius_m: 0.015, height_m: 0.45}
  - {name: chair-2, base: [-1.3, -2.6, 0], radius_m: 0.015, height_m: 0.45}
  - {name: chair-3, base: [-1.7, -3.0, 0], radius_m: 0.015, height_m: 0.45}
  - {name: chair-4, base: [-1.3, -3.0, 0], radius_m: 0.015, height_m: 0.45}
  - {name: table-1, base: [0.8, -2.2, 0], radius_m: 0.03, height_m: 0.75}
  - {name: table-2, base: [1.6, -2.2, 0], radius_m: 0.03, height_m: 0.75}
  - {name: table-3, base: [0.8, -3.0, 0], radius_m: 0.03, height_m: 0.75}
  - {name: table-4, base: [1.6, -3.0, 0], radius_m: 0.03, height_m: 0.75}
  - {name: column, base: [-2.5, -2.0, 0], radius_m: 0.15, height_m: 2.5}
walkers:
  - {name: visitor, from: [-3.0, -1.2, 0], to: [1.5, -3.2, 0], speed_mps: 1.2, pause_s: 0.5}
  - {name: colleague, from: [2.8, -0.6, 0], to: [2.8, -3.3, 0], speed_mps: 0.9, pause_s: 0.3}
