params:
  k_att: 33.02366952962444
  k_rep: 20.823624081652234
  step: 1.1999999945530577
  rho0: 2.000000000482152
provenance:
  campaign: apfa-ccd-robust
  campaign_hash: f41c503ee6fd674d
  date: '2026-12-13T23:17:03'
  desirability: 0.9982959738672599
  predicted:
    path_length:
      mean: 22.485255967095075
      pi:
      - 21.718743837654973
      - 23.251768096535177
    runtime:
      mean: 0.0021472653481802045
      pi:
      - 0.0014736800721616306
      - 0.0031287309658278102
    min_clearance_m:
      mean: 0.8500000072321139
      pi:
      - 0.7234417065346328
      - 0.976558307929595
  confirmation:
    passed: true
    runs: 3
    responses:
      path_length:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 22.834665061385277
        observed_sd: 0.0
        predicted: 22.485255967095075
        pi:
        - 21.718743837654973
        - 23.251768096535177
        pass: true
      runtime:
        n: 3
        failed: 0
        deterministic: false
        observed_mean: 0.0019606214722248045
        observed_sd: 2.409057232793368e-05
        predicted: 0.0021472653481802045
        pi:
        - 0.0016360935033330715
        - 0.00281814484691882
        pass: true
      min_clearance_m:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.8945535563583209
        observed_sd: 0.0
        predicted: 0.8500000072321139
        pi:
        - 0.7234417065346328
        - 0.976558307929595
        pass: true
