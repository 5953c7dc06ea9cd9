params:
  k_att: 50.0
  k_rep: 30.0
  step: 1.00611223
  rho0: 4.0
provenance:
  campaign: apfa-ccd
  campaign_hash: dd19650187af3e2f
  fixed:
    workshop: workshop.yaml
    method: apfa
    timing_repeats: 7
  date: '2026-12-16T13:18:02'
  desirability: 0.989732965
  predicted:
    path_length:
      mean: 35.3265666
      pi:
      - 34.44306453
      - 36.21006866
    runtime:
      mean: 0.0006859951609
      pi:
      - 0.0003999516097
      - 0.001176615744
    min_clearance_m:
      mean: 0.5543519012
      pi:
      - 0.3569106958
      - 0.7517931067
  confirmation:
    passed: true
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 36.01229425
        observed_sd: 0.0
        predicted: 35.3265666
        pi:
        - 34.44306453
        - 36.21006866
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0006270237998
        observed_sd: 2.267118152e-05
        predicted: 0.0006859951609
        pi:
        - 0.0004921825637
        - 0.0009561276556
        pass: true
        verdict: within the 95 % PI
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.5153926477
        observed_sd: 0.0
        predicted: 0.5543519012
        pi:
        - 0.3569106958
        - 0.7517931067
        pass: true
        verdict: within the 95 % PI
