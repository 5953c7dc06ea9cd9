# The reference workshop: a 20 x 30 x 15 m machining hall with machine tools, racks,
# conveyors, a press, a storage tank, a robot cell, a mezzanine and an overhead crane girder.
# The straight line from the start to the goal runs into the west rack row, so a path has to
# detour through the rack aisle and climb over the low equipment and under (or over) the girder.
name: reference-workshop
description: machining hall with rack rows, a mezzanine and an overhead crane girder
bounds: {min: [0, 0, 0], max: [20, 30, 15]}
resolution: 0.25
uav: {radius: 0.3}
altitude: {min: 1.0, max: 13.0}
safety_distance: 1.0
start: [1, 2, 2]
goal: [19, 28, 9]
obstacles:
  # machine tools along the south wall (clearance = safe height above the top)
  - {name: cnc-1, min: [2, 4, 0], max: [5, 7, 3.2], clearance: 0.5}
  - {name: cnc-2, min: [7, 4, 0], max: [10, 7, 3.2], clearance: 0.5}
  - {name: lathe-1, min: [13, 3, 0], max: [17, 6, 2.5], clearance: 0.5}
  - {name: control-cabinet, min: [18.5, 0.5, 0], max: [20, 2.5, 2.2], clearance: 0.3}
  # a row of high-bay racks with one 3 m aisle (x 8..11)
  - {name: rack-west, min: [0, 10, 0], max: [8, 11.5, 6.5], clearance: 0.5, kind: rack}
  - {name: rack-east, min: [11, 10, 0], max: [20, 11.5, 6.5], clearance: 0.5, kind: rack}
  # building columns
  - {name: column-1, center: [10, 8], radius: 0.4, z: [0, 15]}
  - {name: column-2, center: [10, 15], radius: 0.4, z: [0, 15]}
  - {name: column-3, center: [10, 22], radius: 0.4, z: [0, 15]}
  - {name: column-4, center: [3, 27], radius: 0.4, z: [0, 15]}
  # the middle bay
  - {name: conveyor-1, min: [1, 15.5, 0], max: [8.5, 16.5, 1.2], clearance: 0.5, kind: conveyor}
  - {name: press-1, min: [13, 13.5, 0], max: [17.5, 17.5, 4.5], clearance: 1.0}
  - {name: paint-booth, min: [1, 18.5, 0], max: [6, 22, 7.5], clearance: 0.5}
  - {name: tank-1, center: [15, 21], radius: 1.4, z: [0, 6]}
  # overhead crane girder across the hall
  - {name: crane-girder, min: [0, 13, 9.5], max: [20, 13.8, 10.5], kind: structure}
  # north bay: mezzanine on legs, a robot cell, a tall shelf near the goal
  - {name: mezzanine-deck, min: [11, 24, 6.0], max: [17, 28, 6.6], kind: structure}
  - {name: mezzanine-leg-sw, min: [11, 24, 0], max: [11.4, 24.4, 6.0], kind: structure}
  - {name: mezzanine-leg-se, min: [16.6, 24, 0], max: [17, 24.4, 6.0], kind: structure}
  - {name: mezzanine-leg-nw, min: [11, 27.6, 0], max: [11.4, 28, 6.0], kind: structure}
  - {name: mezzanine-leg-ne, min: [16.6, 27.6, 0], max: [17, 28, 6.0], kind: structure}
  - {name: robot-cell, min: [5, 24.5, 0], max: [9, 28.5, 3.0], clearance: 1.0}
  - {name: shelf-north, min: [17.5, 29.2, 0], max: [20, 30, 7.5], clearance: 0.3, kind: rack}
  - {name: conveyor-2, min: [12, 19.0, 0], max: [20, 19.8, 1.5], clearance: 0.5, kind: conveyor}
