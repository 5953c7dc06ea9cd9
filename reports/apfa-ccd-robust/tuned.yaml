params:
  k_att: 10.0
  k_rep: 6.635013474
  step: 0.8983727717
  rho0: 2.0
provenance:
  campaign: apfa-ccd-robust
  campaign_hash: f41c503ee6fd674d
  fixed:
    workshop: workshop.yaml
    method: apfa
    timing_repeats: 3
  date: '2026-12-16T12:04:31'
  desirability: 0.9382804168
  predicted:
    path_length_ratio:
      mean: 1.011819799
      pi:
      - 1.005607292
      - 1.018032306
    runtime_ratio:
      mean: 0.05388062175
      pi:
      - 0.04255303455
      - 0.06822360453
    min_clearance_m:
      mean: 0.5909687163
      pi:
      - 0.5067074484
      - 0.6752299842
    path_length_ratio_sd:
      mean: 0.02302900102
      pi:
      - 0.01714535697
      - 0.03093169125
    runtime_ratio_sd:
      mean: 0.07299361401
      pi:
      - 0.05313312218
      - 0.1002777075
    min_clearance_m_sd:
      mean: 0.1885926803
      pi:
      - 0.1492247315
      - 0.2383465442
  confirmation:
    passed: false
    runs: 3
    responses:
      path_length_ratio:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 1.021833638
        observed_sd: 0.0
        predicted: 1.011819799
        pi:
        - 1.005607292
        - 1.018032306
        pass: false
        verdict: 'outside: worse than predicted'
      runtime_ratio:
        n: 3
        failed: 0
        deterministic: false
        observed_mean: 0.07197406529
        observed_sd: 0.007497689269
        predicted: 0.05388062175
        pi:
        - 0.04505998621
        - 0.06442792475
        pass: false
        verdict: 'outside: worse than predicted'
      min_clearance_m:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.5862839577
        observed_sd: 0.0
        predicted: 0.5909687163
        pi:
        - 0.5067074484
        - 0.6752299842
        pass: true
        verdict: within the 95 % PI
      path_length_ratio_sd:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.01669531488
        observed_sd: 0.0
        predicted: 0.02302900102
        pi:
        - 0.01714535697
        - 0.03093169125
        pass: false
        verdict: 'outside: below the PI'
      runtime_ratio_sd:
        n: 3
        failed: 0
        deterministic: false
        observed_mean: 0.0981767042
        observed_sd: 0.01644934666
        predicted: 0.07299361401
        pi:
        - 0.05801065487
        - 0.09184636337
        pass: false
        verdict: 'outside: above the PI'
      min_clearance_m_sd:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.1938262193
        observed_sd: 0.0
        predicted: 0.1885926803
        pi:
        - 0.1492247315
        - 0.2383465442
        pass: true
        verdict: within the 95 % PI
