params:
  k_att: 10.0
  k_rep: 30.0
  step: 0.4844115
  rho0: 2.0
  speed_mps: 1.332994
  replan_every_s: 0.5
provenance:
  campaign: warehouse-dynamic
  campaign_hash: a2026ddb32712833
  fixed:
    workshop: warehouse_traffic.yaml
    method: apfa
    timing_repeats: 1
    horizon_s: 5.0
    near_miss_m: 0.5
    failure: record
  date: '2026-12-24T02:34:06'
  desirability: 0.6013822232
  predicted:
    arrival_s:
      mean: 8.257675365
      pi:
      - 7.183908163
      - 9.331442567
    collisions:
      mean: -2.310798219e-09
      pi:
      - -0.133211904
      - 0.1332118994
    min_dynamic_clearance_m:
      mean: 0.5278362585
      pi:
      - 0.4547867174
      - 0.6008857995
    success:
      mean: 1.0
      pi:
      - 1.0
      - 1.0
    arrival_s_sd:
      mean: 4.314282276
      pi:
      - 3.64677971
      - 5.103963781
  confirmation:
    passed: true
    runs: 3
    responses:
      arrival_s:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 8.537749991
        observed_sd: 0.0
        predicted: 8.257675365
        pi:
        - 7.183908163
        - 9.331442567
        pass: true
        verdict: within the 95 % PI
      collisions:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.0
        observed_sd: 0.0
        predicted: -2.310798219e-09
        pi:
        - -0.133211904
        - 0.1332118994
        pass: true
        verdict: within the 95 % PI
      min_dynamic_clearance_m:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 0.5462140465
        observed_sd: 0.0
        predicted: 0.5278362585
        pi:
        - 0.4547867174
        - 0.6008857995
        pass: true
        verdict: within the 95 % PI
      success:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 1.0
        observed_sd: 0.0
        predicted: 1.0
        pi:
        - 1.0
        - 1.0
        pass: true
        verdict: within the 95 % PI
      arrival_s_sd:
        n: 3
        failed: 0
        deterministic: true
        observed_mean: 4.111656931
        observed_sd: 0.0
        predicted: 4.314282276
        pi:
        - 3.64677971
        - 5.103963781
        pass: true
        verdict: within the 95 % PI
