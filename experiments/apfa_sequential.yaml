# Sequential RSM as Box and Wilson meant it (README: "Sequential RSM"), on the paper's flight.
# Stage 1, this file: a 2^(4-1) screen (generator D = ABC, resolution IV: main effects are clear of
# two-factor interactions) with 4 centre points over a box wider than the paper's (k_att 10..50,
# k_rep 6..30, step 0.2..1.2, rho0 2..4), 12 runs, a first-order model and the curvature test.
# Then: rsm-tune steepest (descent of path length, run until it stops improving), rsm-tune recentre
# at the best step as a 2^4 factorial (stage 2) and rsm-tune augment into a face-centred CCD.
# The hard limits (min, max) keep the path and the new boxes where the planner's parameters are valid.
name: apfa-sequential
description: APFA* gains found by sequential RSM (screen, steepest descent, factorial, CCD)
target: planner.adapter:evaluate
fixed: {workshop: workshop.yaml, method: apfa, timing_repeats: 7}
factors:
  - {name: k_att, symbol: A, low: 10, high: 90, min: 1}
  - {name: k_rep, symbol: B, low: 4, high: 36, min: 0}
  - {name: step, symbol: C, low: 0.2, high: 1.6, units: m, min: 0.1, max: 3}
  - {name: rho0, symbol: D, low: 1.5, high: 4.5, units: m, min: 0.5, max: 8}
design: {type: fracfact, generators: "a b c abc", center: 4, randomize: true, seed: 1}
scenarios:
  - {name: paper, start: [1, 2, 2], goal: [19, 28, 9]}
# The responses, goals and limits of apfa_ccd.yaml, so that the answers compare.
responses:
  - {name: path_length, symbol: L, units: m, goal: minimize, lower: 35.5}
  - {name: runtime, symbol: T, units: s, goal: minimize, transform: log, lower: 0.0003}
  - {name: min_clearance_m, symbol: S, units: m, goal: in_range, lower: 0.5, upper: 5.0}
analysis: {model: linear}
optimize: {starts: 40, seed: 1}
confirm: {runs: 5}
# The held-out flights and baselines of apfa_ccd.yaml: each stage's answer is judged on them.
validation:
  scenarios: {random: {count: 50, seed: 23}}
  baselines:
    centre: {k_att: 30, k_rep: 18, step: 0.7, rho0: 3}
    "A*": {method: astar}
executor: {kind: serial}
output: ../reports/apfa-sequential
