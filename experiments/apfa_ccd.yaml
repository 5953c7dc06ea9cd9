# The paper's section 5 campaign: APFA* tuned by RSM on the reference workshop.
# A face-centred CCD (three levels) in four factors with 6 centre points: 16 + 8 + 6 = 30 runs.
# Path length L is deterministic; runtime T is the median of repeated plans, so that timing
# noise stays under control (the runs are serial: parallel workers share cores).
name: apfa-ccd
description: APFA* gains tuned by response surface methodology (Machines 2025, 13(10), 967, section 5)
target: planner.adapter:evaluate
fixed: {workshop: workshop.yaml, method: apfa, timing_repeats: 7}
factors:
  - {name: k_att, symbol: A, low: 10, high: 50}
  - {name: k_rep, symbol: B, low: 6, high: 30}
  - {name: step, symbol: C, low: 0.2, high: 1.2, units: m}
  - {name: rho0, symbol: D, low: 2, high: 4, units: m}
design: {type: ccd, alpha: face, center: 6, randomize: true, seed: 1}
replicates: 1
scenarios:
  - {name: paper, start: [1, 2, 2], goal: [19, 28, 9]}
# Runtime spans two orders of magnitude over the design, so it is modelled on the log scale
# (Box-Cox recommends it). The paper's constraint 2, obstacle safety distance, enters the
# optimisation as a constraint on the path's true minimum clearance: at least 0.5 m, the UAV's 0.3 m
# radius and 0.2 m of air (the paper gives no number; with exact free space the planners may pass
# within a few centimetres of the radius, so the constraint asks for more).
# Goal limits: a path of 35.5 m or less (the paper's APFA* reached 35.8 m) and a plan of 0.3 ms
# or less count as fully desirable; without them D is 1 on a plateau beyond the observed range.
responses:
  - {name: path_length, symbol: L, units: m, goal: minimize, lower: 35.5}
  - {name: runtime, symbol: T, units: s, goal: minimize, transform: log, lower: 0.0003}
  - {name: min_clearance_m, symbol: S, units: m, goal: in_range, lower: 0.5, upper: 5.0}
analysis: {model: quadratic, reduce: backward, alpha: 0.05, hierarchy: true}
# The effects the paper states in section 5.3 (the text around Figures 7 and 8), checked against our
# fitted models after the analysis: a check on how faithful the reproduction is, not numbers to fit.
claims:
  - {response: path_length, factor: step, from: 0.2, to: 1.2, at: {k_att: 10}, change_pct: 23, source: "paper 5.3"}
  - {response: path_length, factor: k_att, from: 10, to: 50, at: {step: 1.2}, change_pct: -15, source: "paper 5.3"}
  - {response: path_length, factor: step, from: 0.2, to: 1.2, at: {k_rep: 30}, change_pct: 9, source: "paper 5.3"}
  - {response: path_length, factor: k_rep, from: 6, to: 30, at: {step: 1.2}, change_pct: 8, source: "paper 5.3"}
  - {response: runtime, factor: step, from: 0.2, to: 1.2, at: {k_att: 50}, change_pct: -84, source: "paper 5.3"}
  - {response: runtime, factor: k_att, from: 10, to: 50, at: {step: 0.2}, change_pct: 73, source: "paper 5.3"}
  - {response: runtime, factor: rho0, from: 2, to: 4, at: {k_att: 10}, change_pct: -62, source: "paper 5.3"}
  - {response: runtime, factor: k_att, from: 10, to: 50, at: {rho0: 4}, change_pct: 180, source: "paper 5.3"}
optimize: {starts: 40, seed: 1}
confirm: {runs: 5}
# Held-out validation: after the confirmation, the tuned gains, APFA*'s defaults, the design centre
# (what a hand tuner picking the middle of the box would fly) and A* plan 50 random free flights that
# no training run used (planner.adapter:random_scenarios, seed 23: the robust campaign's training
# flights are seed 11, the comparison suite's seed 7). validation.json and section 5 of the report.
validation:
  scenarios: {random: {count: 50, seed: 23}}
  baselines:
    centre: {k_att: 30, k_rep: 18, step: 0.7, rho0: 3}
    "A*": {method: astar}
executor: {kind: serial}
output: ../reports/apfa-ccd
