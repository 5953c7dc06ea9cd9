params:
  k_att: 10.0
  k_rep: 36.0
  step: 1.6
  rho0: 4.5
provenance:
  campaign: apfa-sequential
  campaign_hash: 102530a8755601b1
  date: '2026-12-14T04:03:49'
  desirability: 0.872910028056346
  predicted:
    path_length:
      mean: 35.752951730306734
      pi:
      - 34.26178520067732
      - 37.244118259936144
    runtime:
      mean: 0.00458112971889544
      pi:
      - 0.002045594573693763
      - 0.010259486298622167
    min_clearance_m:
      mean: 0.941521581998904
      pi:
      - 0.19224512710372066
      - 1.6907980368940874
  confirmation:
    passed: false
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 36.977487980949235
        observed_sd: 0.0
        predicted: 35.752951730306734
        pi:
        - 34.26178520067732
        - 37.244118259936144
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0022660096001345664
        observed_sd: 3.314421954847438e-05
        predicted: 0.00458112971889544
        pi:
        - 0.0025982658906895635
        - 0.008077213951254719
        pass: false
        verdict: 'outside: better than predicted'
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.5708517148460018
        observed_sd: 0.0
        predicted: 0.941521581998904
        pi:
        - 0.19224512710372066
        - 1.6907980368940874
        pass: true
        verdict: within the 95 % PI
