params:
  k_att: 10.00000022
  k_rep: 6.000000055
  step: 1.020023679
  rho0: 3.999999985
provenance:
  campaign: warehouse-ccd
  campaign_hash: 7a561209ba239094
  fixed:
    workshop: warehouse.yaml
    method: apfa
    timing_repeats: 3
  date: '2026-12-16T13:16:13'
  desirability: 1.0
  predicted:
    path_length:
      mean: 13.70018043
      pi:
      - 13.64056794
      - 13.75979293
    runtime:
      mean: 0.0002616758645
      pi:
      - 0.0001460489
      - 0.0004688447366
    min_clearance_m:
      mean: 0.9045264634
      pi:
      - 0.8923677297
      - 0.9166851971
  confirmation:
    passed: false
    runs: 3
    responses:
      path_length:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 13.84380641
        observed_sd: 0.0
        predicted: 13.70018043
        pi:
        - 13.64056794
        - 13.75979293
        pass: false
        verdict: 'outside: worse than predicted'
      runtime:
        n: 3
        failed: 0
        deterministic: false
        observed_mean: 0.0003985206667
        observed_sd: 5.933502991e-05
        predicted: 0.0002616758645
        pi:
        - 0.0001740865929
        - 0.0003933344717
        pass: false
        verdict: 'outside: worse than predicted'
      min_clearance_m:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.9012859207
        observed_sd: 0.0
        predicted: 0.9045264634
        pi:
        - 0.8923677297
        - 0.9166851971
        pass: true
        verdict: within the 95 % PI
