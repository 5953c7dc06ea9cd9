params:
  k_att: 33.038566202455776
  k_rep: 20.953293736997562
  step: 1.1999999968431152
  rho0: 2.0000015562373106
provenance:
  campaign: apfa-ccd-robust
  campaign_hash: 1ec0829de778c9c4
  date: '2026-12-13T09:30:14'
  desirability: 0.9982683844646263
  predicted:
    path_length:
      mean: 22.48468416535605
      pi:
      - 21.71796688722257
      - 23.25140144348953
    runtime:
      mean: 0.0021529824776243445
      pi:
      - 0.001477496954619633
      - 0.003137288056306541
    min_clearance_m:
      mean: 0.8506171983756795
      pi:
      - 0.7240250257158024
      - 0.9772093710355566
  confirmation:
    passed: true
    runs: 3
    responses:
      path_length:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 22.834665077939707
        observed_sd: 0.0
        predicted: 22.48468416535605
        pi:
        - 21.71796688722257
        - 23.25140144348953
        pass: true
      runtime:
        n: 3
        failed: 0
        deterministic: false
        observed_mean: 0.001928305694466164
        observed_sd: 8.423818728255983e-06
        predicted: 0.0021529824776243467
        pi:
        - 0.0016402854581093558
        - 0.002825931014654181
        pass: true
      min_clearance_m:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.8945535572281348
        observed_sd: 0.0
        predicted: 0.8506171983756795
        pi:
        - 0.7240250257158024
        - 0.9772093710355566
        pass: true
