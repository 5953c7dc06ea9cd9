params:
  k_att: 58.6
  k_rep: 39.905216792623335
  step: 1.822
  rho0: 4.585392109442817
provenance:
  campaign: apfa-sequential-2
  campaign_hash: f3b288019b394d8a
  date: '2026-12-14T04:05:13'
  desirability: 0.9931162723605503
  predicted:
    path_length:
      mean: 35.499988047662
      pi:
      - 34.21469336371215
      - 36.78528273161185
    runtime:
      mean: 0.0005507871211397153
      pi:
      - 0.0002695677752030324
      - 0.0011253810014379
    min_clearance_m:
      mean: 0.5000000120844932
      pi:
      - 0.02312495776378004
      - 0.9768750664052064
  confirmation:
    passed: true
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 35.55270042798312
        observed_sd: 0.0
        predicted: 35.499988047662
        pi:
        - 34.21469336371215
        - 36.78528273161185
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0006792936015699525
        observed_sd: 8.59554244881319e-06
        predicted: 0.0005507871211397153
        pi:
        - 0.0003307280114284853
        - 0.0009172686991436575
        pass: true
        verdict: within the 95 % PI
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.5656911942841096
        observed_sd: 0.0
        predicted: 0.5000000120844932
        pi:
        - 0.023124957763779985
        - 0.9768750664052064
        pass: true
        verdict: within the 95 % PI
