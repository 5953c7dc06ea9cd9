params:
  k_att: 61.10499197098196
  k_rep: 36.0
  step: 1.5999999999999994
  rho0: 4.5
provenance:
  campaign: apfa-sequential
  campaign_hash: 102530a8755601b1
  date: '2026-12-14T04:09:38'
  desirability: 0.8699079606676602
  predicted:
    path_length:
      mean: 35.92837137093931
      pi:
      - 34.49255721593521
      - 37.36418552594341
    runtime:
      mean: 0.004088568573728302
      pi:
      - 0.00304829616166341
      - 0.005483848056599853
    min_clearance_m:
      mean: 0.745149740402218
      pi:
      - 0.023686564711730362
      - 1.4666129160927057
  confirmation:
    passed: false
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 35.64830410550607
        observed_sd: 0.0
        predicted: 35.9283713709393
        pi:
        - 34.4925572159352
        - 37.364185525943405
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0014627598007791675
        observed_sd: 5.994181501557487e-05
        predicted: 0.004088568573728305
        pi:
        - 0.003353942190087791
        - 0.004984102895834693
        pass: false
        verdict: 'outside: better than predicted'
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.5104028466873569
        observed_sd: 0.0
        predicted: 0.745149740402218
        pi:
        - 0.023686564711730362
        - 1.4666129160927057
        pass: true
        verdict: within the 95 % PI
