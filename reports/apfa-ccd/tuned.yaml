params:
  k_att: 39.273359008776175
  k_rep: 30.0
  step: 1.0145604697952804
  rho0: 2.4988086178804427
provenance:
  campaign: apfa-ccd
  campaign_hash: d99574525d536a2a
  date: '2026-12-13T09:19:28'
  desirability: 0.9970540055910422
  predicted:
    path_length:
      mean: 35.499999997199446
      pi:
      - 34.34304859097018
      - 36.656951403428714
    runtime:
      mean: 0.0007499979742491859
      pi:
      - 0.00010753622499695226
      - 0.005230767226521341
    min_clearance_m:
      mean: 0.8816026715599923
      pi:
      - 0.5351138498519106
      - 1.228091493268074
  confirmation:
    passed: true
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 35.80495307168296
        observed_sd: 0.0
        predicted: 35.499999997199446
        pi:
        - 34.34304859097018
        - 36.656951403428714
        pass: true
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.000814401000206999
        observed_sd: 5.9721742794628594e-05
        predicted: 0.0007499979742491859
        pi:
        - 0.00027675409534987105
        - 0.0020324792688858925
        pass: true
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.8570150264790002
        observed_sd: 1.2412670766236366e-16
        predicted: 0.8816026715599923
        pi:
        - 0.5351138498519106
        - 1.228091493268074
        pass: true
