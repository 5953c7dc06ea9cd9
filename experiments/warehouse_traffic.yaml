# The AWS RoboMaker small warehouse (experiments/warehouse.yaml) with traffic on its floor (issue 40): two
# forklifts and a person, each going to and fro on its own lane (repeat: pingpong), from t = 0.
# - forklift-1 (1.2 x 2.5 m, 2.2 m high) drives the west aisle north and back, 13 m in 14 s (0.93 m/s);
# - forklift-2 crosses the open bay east and back, 3.5 m in 5 s (0.7 m/s);
# - a person (a cylinder of 0.35 m radius, 1.9 m tall) walks the east lane north and back, 5.5 m in 4.6 s
#   (1.2 m/s).
# The UAV flies at speed_mps (1 m/s) and may climb over the traffic (the band is 0.5 to 8 m).
name: small-warehouse-traffic
description: the AWS RoboMaker small warehouse with two forklifts and a walking person
obstacles:
  - {world: ../worlds/aws-robomaker-small-warehouse/worlds/small_warehouse.world}
resolution: 0.25
uav: {radius: 0.3}
altitude: {min: 0.5, max: 8.0}
safety_distance: 1.0
speed_mps: 1.0
time_step_s: 0.25
moving:
  - {name: forklift-1, kind: forklift, min: [-4.3, -8.5, 0.0], max: [-3.1, -6.0, 2.2], repeat: pingpong,
     trajectory: [[0, 0, 0, 0], [14, 0, 13, 0]]}
  - {name: forklift-2, kind: forklift, min: [-4.0, -3.6, 0.0], max: [-1.5, -2.4, 2.2], repeat: pingpong,
     trajectory: [[0, 0, 0, 0], [5, 3.5, 0, 0]]}
  - {name: person, kind: person, center: [1.0, 1.5], radius: 0.35, z: [0.0, 1.9], repeat: pingpong,
     trajectory: [[0, 0, 0, 0], [4.6, 0, 5.5, 0]]}
