params:
  k_att: 58.6
  k_rep: 40.09114612209426
  step: 1.822
  rho0: 4.6479999999691595
provenance:
  campaign: apfa-sequential-2
  campaign_hash: f3b288019b394d8a
  date: '2026-12-14T04:09:54'
  desirability: 0.9943157582625692
  predicted:
    path_length:
      mean: 35.50000000003522
      pi:
      - 34.189382079668164
      - 36.81061792040228
    runtime:
      mean: 0.0005070724169721262
      pi:
      - 0.00025028695485110233
      - 0.0010273105772009492
    min_clearance_m:
      mean: 0.5057162451338911
      pi:
      - 0.01944566471878928
      - 0.991986825548993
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
        predicted: 35.50000000003522
        pi:
        - 34.189382079668164
        - 36.81061792040228
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0007525529996200931
        observed_sd: 3.404828454564629e-05
        predicted: 0.0005070724169721258
        pi:
        - 0.0003035233839556967
        - 0.000847125624072127
        pass: true
        verdict: within the 95 % PI
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.5656911942841096
        observed_sd: 0.0
        predicted: 0.505716245133891
        pi:
        - 0.019445664718789113
        - 0.991986825548993
        pass: true
        verdict: within the 95 % PI
