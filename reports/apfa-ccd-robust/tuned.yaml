params:
  k_att: 10.0
  k_rep: 6.75048808233122
  step: 0.9827240402669875
  rho0: 2.0
provenance:
  campaign: apfa-ccd-robust
  campaign_hash: f41c503ee6fd674d
  date: '2026-12-14T01:47:34'
  desirability: 1.0
  predicted:
    path_length:
      mean: 22.30635886782655
      pi:
      - 22.160528256951633
      - 22.452189478701467
    runtime:
      mean: 0.003772439680234616
      pi:
      - 0.0030627983605493103
      - 0.004646502794410624
    min_clearance_m:
      mean: 0.5981117663534264
      pi:
      - 0.5136666990604459
      - 0.682556833646407
  confirmation:
    passed: true
    runs: 3
    responses:
      path_length:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 22.430865968969584
        observed_sd: 0.0
        predicted: 22.30635886782655
        pi:
        - 22.160528256951633
        - 22.452189478701467
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 3
        failed: 0
        deterministic: false
        observed_mean: 0.003377743305640656
        observed_sd: 7.21256546677286e-05
        predicted: 0.003772439680234616
        pi:
        - 0.0032424316686414396
        - 0.004389082822822133
        pass: true
        verdict: within the 95 % PI
      min_clearance_m:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.6096016798059903
        observed_sd: 0.0
        predicted: 0.5981117663534264
        pi:
        - 0.5136666990604459
        - 0.682556833646407
        pass: true
        verdict: within the 95 % PI
