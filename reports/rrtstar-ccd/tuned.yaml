params:
  max_iterations: 250
  range: 1.0
  goal_bias: 0.18846875045876177
  rewire_factor: 1.3686788454369199
provenance:
  campaign: rrtstar-ccd
  campaign_hash: 25f3ce654bf52965
  date: '2026-12-14T04:47:54'
  desirability: 0.7695590262417713
  predicted:
    path_length:
      mean: 33.57894974203183
      pi:
      - 32.29882112066137
      - 34.85907836340229
    runtime:
      mean: 0.0036307392569929434
      pi:
      - 0.0028441534475793545
      - 0.004634865099662269
    success:
      mean: 0.895257640100108
      pi:
      - 0.4217938703092016
      - 1.3687214098910143
  confirmation:
    passed: true
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 33.44969586258901
        observed_sd: 0.4548471907062347
        predicted: 33.57894974203183
        pi:
        - 32.87779441959924
        - 34.28010506446442
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.004000608799833572
        observed_sd: 0.0005299811299513877
        predicted: 0.0036307392569929434
        pi:
        - 0.003195311320598797
        - 0.00412550334838714
        pass: true
        verdict: within the 95 % PI
      success:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 1.0
        observed_sd: 0.0
        predicted: 0.895257640100108
        pi:
        - 0.4217938703092016
        - 1.3687214098910143
        pass: true
        verdict: within the 95 % PI
