params:
  k_att: 61.10499197
  k_rep: 36.0
  step: 1.6
  rho0: 4.5
provenance:
  campaign: apfa-sequential
  campaign_hash: 102530a8755601b1
  fixed:
    workshop: workshop.yaml
    method: apfa
    timing_repeats: 7
  date: '2026-12-16T13:18:35'
  desirability: 0.8699079607
  predicted:
    path_length:
      mean: 35.92837137
      pi:
      - 34.49255722
      - 37.36418553
    runtime:
      mean: 0.004088568574
      pi:
      - 0.003048296162
      - 0.005483848057
    min_clearance_m:
      mean: 0.7451497404
      pi:
      - 0.02368656471
      - 1.466612916
  confirmation:
    passed: false
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 35.64830411
        observed_sd: 0.0
        predicted: 35.92837137
        pi:
        - 34.49255722
        - 37.36418553
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.001462759801
        observed_sd: 5.994181502e-05
        predicted: 0.004088568574
        pi:
        - 0.00335394219
        - 0.004984102896
        pass: false
        verdict: 'outside: better than predicted'
      min_clearance_m:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 0.5104028467
        observed_sd: 0.0
        predicted: 0.7451497404
        pi:
        - 0.02368656471
        - 1.466612916
        pass: true
        verdict: within the 95 % PI
