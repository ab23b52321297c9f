# tests/data/scenes/clutter_standing.yaml — the stated limit of one scan plane:
# the room of clutter_room.yaml without spheres, with a 55 mm post there from
# the start and a person who walks in and stands still for 4 s at each end of
# the path.  A leg or a post of sphere-like radius cuts the plane in the circle
# a sphere would: the post may lock only as "standing", the legs of the person
# standing still may lock (the solver matches no surveyed sphere to them).
scanner:
  name: rear
  pose: [0, 0, 0.4, 90, 0, 0]
  frequency_hz: 25
  resolution_deg: 0.1667
  sigma_r_m: 0.007
  spot_mrad: 5
walls:
  - {name: back-left, from: [-3.5, -3.6, 0], to: [-0.45, -3.6, 0], height_m: 2.5}
  - {name: back-right, from: [0.45, -3.6, 0], to: [3.5, -3.6, 0], height_m: 2.5}
  - {name: left, from: [-3.5, -3.6, 0], to: [-3.5, -0.5, 0], height_m: 2.5}
poles:
  - {name: post, base: [1.0, -2.0, 0], radius_m: 0.055, height_m: 1.2}
walkers:
  - {name: waiting, from: [-2.0, -1.5, 0], to: [-0.5, -2.6, 0], speed_mps: 1.0, pause_s: 4}
