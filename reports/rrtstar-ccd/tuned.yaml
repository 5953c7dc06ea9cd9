params:
  max_iterations: 250
  range: 1.0
  goal_bias: 0.1884687505
  rewire_factor: 1.368678845
provenance:
  campaign: rrtstar-ccd
  campaign_hash: 25f3ce654bf52965
  fixed:
    workshop: workshop.yaml
    method: rrtstar
    failure: record
  date: '2026-12-16T13:19:28'
  desirability: 0.7695590262
  predicted:
    path_length:
      mean: 33.57894974
      pi:
      - 32.29882112
      - 34.85907836
    runtime:
      mean: 0.003630739257
      pi:
      - 0.002844153448
      - 0.0046348651
    success:
      mean: 0.8952576401
      pi:
      - 0.4217938703
      - 1.36872141
  confirmation:
    passed: true
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 33.44969586
        observed_sd: 0.4548471907
        predicted: 33.57894974
        pi:
        - 32.87779442
        - 34.28010506
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0040006088
        observed_sd: 0.00052998113
        predicted: 0.003630739257
        pi:
        - 0.003195311321
        - 0.004125503348
        pass: true
        verdict: within the 95 % PI
      success:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 1.0
        observed_sd: 0.0
        predicted: 0.8952576401
        pi:
        - 0.4217938703
        - 1.36872141
        pass: true
        verdict: within the 95 % PI
