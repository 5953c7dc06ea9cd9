params:
  k_att: 50.0
  k_rep: 30.0
  step: 1.0061122298912335
  rho0: 3.9999999999999996
provenance:
  campaign: apfa-ccd
  campaign_hash: dd19650187af3e2f
  date: '2026-12-14T01:47:18'
  desirability: 0.9897329650259598
  predicted:
    path_length:
      mean: 35.32656659731771
      pi:
      - 34.44306453424244
      - 36.21006866039298
    runtime:
      mean: 0.0006859951609239077
      pi:
      - 0.000399951609722222
      - 0.0011766157439342623
    min_clearance_m:
      mean: 0.554351901222104
      pi:
      - 0.3569106957604967
      - 0.7517931066837112
  confirmation:
    passed: true
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 36.012294247893294
        observed_sd: 0.0
        predicted: 35.32656659731771
        pi:
        - 34.44306453424244
        - 36.21006866039298
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0006270237998251104
        observed_sd: 2.2671181515562306e-05
        predicted: 0.0006859951609239077
        pi:
        - 0.0004921825637451247
        - 0.0009561276556207124
        pass: true
        verdict: within the 95 % PI
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.515392647730641
        observed_sd: 0.0
        predicted: 0.554351901222104
        pi:
        - 0.3569106957604967
        - 0.7517931066837112
        pass: true
        verdict: within the 95 % PI
