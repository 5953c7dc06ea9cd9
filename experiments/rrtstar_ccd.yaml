# OMPL's RRT* on the paper's flight, tuned by RSM over its three parameters (README: "Tuning OMPL's RRT*").
# RRT* is random: each run gets its own stable seed (from the design seed and the run's design point,
# replicate and scenario), so the 3 replicates of each point differ and pure error is real.
# Ranges, from OMPL's documentation and defaults: range (the longest motion, m) 1 to 7 (OMPL's
# default is a fifth of the space's longest extent, 7.6 m here); goal_bias 0.02 to 0.2 (default 0.05);
# rewire_factor 1.0 to 2.0 (default 1.1; above 1 keeps RRT* asymptotically optimal). 250 iterations
# (max_iterations, so that a seed reproduces a path): short enough that short motions sometimes fail,
# which the success response records (failure: record returns success 0 instead of a failed run).
name: rrtstar-ccd
description: OMPL's RRT* tuned by response surface methodology on the paper's flight
target: planner.adapter:evaluate
fixed: {workshop: workshop.yaml, method: rrtstar, max_iterations: 250, failure: record}
factors:
  - {name: range, symbol: A, low: 1.0, high: 7.0, units: m, min: 0.1}
  - {name: goal_bias, symbol: B, low: 0.02, high: 0.2, min: 0.0, max: 1.0}
  - {name: rewire_factor, symbol: C, low: 1.0, high: 2.0, min: 0.1}
design: {type: ccd, alpha: face, center: 4, randomize: true, seed: 5}
replicates: 3
scenarios:
  - {name: paper, start: [1, 2, 2], goal: [19, 28, 9]}
responses:
  - {name: path_length, symbol: L, units: m, goal: minimize}
  - {name: runtime, symbol: T, units: s, goal: minimize, transform: log}
  - {name: success, symbol: P, goal: maximize, lower: 0.5, upper: 1.0}
analysis: {model: quadratic, reduce: backward, alpha: 0.05, hierarchy: true}
optimize: {starts: 40, seed: 1}
confirm: {runs: 5}
# Held-out: the tuned parameters, RRT*'s OMPL defaults and RRTConnect on 50 random free flights
# (seed 23, as the APFA* campaigns).
validation:
  scenarios: {random: {count: 50, seed: 23}}
  baselines:
    RRTConnect: {method: rrtconnect}
executor: {kind: serial}
output: ../reports/rrtstar-ccd
