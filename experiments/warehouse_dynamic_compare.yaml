# Issue 40's comparison among the warehouse's traffic (experiments/warehouse_traffic.yaml), on the four
# flights of experiments/warehouse_dynamic.yaml at the traffic's own speed: static APFA* (static_plan: it
# plans around the static geometry only and flies its path at speed_mps among the traffic), SIPP-APFA* told
# the trajectories (planned once), receding-horizon APFA* and A* that see only the obstacles' positions and
# velocities every second (planner.receding), OMPL's RRTConnect (the ompl extra; static geometry only, as
# static APFA*), and RRTConnect with replanning: every second around each obstacle's predicted sweep over the
# 5 s horizon, a static box (planner.swept), seeded seed + k at the k-th replanning. min_dynamic_clearance_m
# is the least distance to a moving obstacle over the flight: under the UAV radius (0.3 m) is a collision.
name: warehouse-dynamic-planners
workshop: warehouse_traffic.yaml
arms:
  - {name: "APFA* static", method: apfa, static_plan: true}
  - {name: "SIPP-APFA*", method: apfa}
  - {name: "APFA* receding", method: apfa, replan_every_s: 1.0, horizon_s: 5.0}
  - {name: "A* receding", method: astar, replan_every_s: 1.0, horizon_s: 5.0}
  - {name: RRTConnect, method: rrtconnect, params: {max_iterations: 250}}
  - {name: "RRTConnect receding", method: rrtconnect, replan_every_s: 1.0, horizon_s: 5.0, params: {max_iterations: 250}}
scenarios:
  - {name: west-aisle, start: [-3.7, -9.0, 1.2], goal: [-3.7, 8.0, 1.5]}
  - {name: bay, start: [-2.0, -5.0, 1.0], goal: [2.0, -1.0, 1.0]}
  - {name: east-lane, start: [1.5, 0.5, 1.2], goal: [-0.2, 7.5, 1.5]}
  - {name: cross, start: [-3.5, 0.0, 1.5], goal: [1.5, 6.0, 1.0]}
replicates: 1
metrics: [arrival_s, min_dynamic_clearance_m, length_m, runtime_s]
goals: {arrival_s: min, min_dynamic_clearance_m: max, length_m: min, runtime_s: min}
executor: {kind: serial}
output: ../reports/warehouse-dynamic-planners
