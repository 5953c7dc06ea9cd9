params:
  k_att: 10.0
  k_rep: 6.0
  step: 0.781104
  rho0: 2.0
provenance:
  campaign: warehouse-ccd
  campaign_hash: 0d82ffb1e1f9170c
  fixed:
    workshop: warehouse.yaml
    method: apfa
    timing_repeats: 3
  date: '2026-12-23T21:10:01'
  desirability: 1.0
  predicted:
    path_length:
      mean: 13.68504797
      pi:
      - 13.62553024
      - 13.7445657
    runtime:
      mean: 0.0001961279577
      pi:
      - 8.70266632e-05
      - 0.0004420044891
    min_clearance_m:
      mean: 0.9129074991
      pi:
      - 0.9008729649
      - 0.9249420334
  confirmation:
    passed: false
    runs: 3
    responses:
      path_length:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 13.70983179
        observed_sd: 2.175583929e-15
        predicted: 13.68504797
        pi:
        - 13.62553024
        - 13.7445657
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 3
        failed: 0
        deterministic: false
        observed_mean: 0.0004372688333
        observed_sd: 0.0002957674579
        predicted: 0.0001961279577
        pi:
        - 0.0001124191956
        - 0.0003421673282
        pass: false
        verdict: 'outside: worse than predicted'
      min_clearance_m:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.868902771
        observed_sd: 0.0
        predicted: 0.9129074991
        pi:
        - 0.9008729649
        - 0.9249420334
        pass: false
        verdict: 'outside: below the PI'
