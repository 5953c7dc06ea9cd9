params:
  k_att: 39.27780158040175
  k_rep: 30.0
  step: 1.0143384487370708
  rho0: 2.499087486878433
provenance:
  campaign: apfa-ccd
  campaign_hash: dd19650187af3e2f
  date: '2026-12-13T23:16:40'
  desirability: 0.9970540053029197
  predicted:
    path_length:
      mean: 35.49999999886085
      pi:
      - 34.343100810415905
      - 36.6568991873058
    runtime:
      mean: 0.0007499980181947135
      pi:
      - 0.00010753810292550929
      - 0.005230676495061794
    min_clearance_m:
      mean: 0.8816709423718107
      pi:
      - 0.535188738360274
      - 1.2281531463833473
  confirmation:
    passed: true
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 35.80353609713147
        observed_sd: 0.0
        predicted: 35.49999999886085
        pi:
        - 34.343100810415905
        - 36.6568991873058
        pass: true
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0010551289999966684
        observed_sd: 2.2721392078766563e-05
        predicted: 0.0007499980181947135
        pi:
        - 0.00027676349586240785
        - 0.0020324104721369833
        pass: true
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.8586903667821689
        observed_sd: 0.0
        predicted: 0.8816709423718108
        pi:
        - 0.5351887383602741
        - 1.2281531463833475
        pass: true
