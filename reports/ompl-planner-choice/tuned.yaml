params:
  max_iterations: 250
  planner: rrtconnect
  range: 1.0
  goal_bias: 0.2
provenance:
  campaign: ompl-planner-choice
  campaign_hash: f9f148ee12782622
  fixed:
    workshop: workshop.yaml
    failure: record
  date: '2026-12-16T12:09:55'
  desirability: 0.612908226
  predicted:
    path_length:
      mean: 22.30826046
      pi:
      - 19.65791537
      - 24.95860554
    runtime:
      mean: 0.002174518462
      pi:
      - 0.0007561808155
      - 0.006253174433
    success:
      mean: 1.0
      pi:
      - 0.7333904999
      - 1.2666095
  confirmation:
    passed: false
    runs: 5
    responses:
      path_length:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 22.59240538
        observed_sd: 0.1884351986
        predicted: 22.30826046
        pi:
        - 21.04115315
        - 23.57536776
        pass: true
        verdict: within the 95 % PI
      runtime:
        n: 5
        failed: 0
        deterministic: false
        observed_mean: 0.0078506105
        observed_sd: 0.00541363879
        predicted: 0.002174518462
        pi:
        - 0.001137905188
        - 0.004155469711
        pass: false
        verdict: 'outside: worse than predicted'
      success:
        n: 5
        failed: 0
        deterministic: true
        observed_mean: 1.0
        observed_sd: 0.0
        predicted: 1.0
        pi:
        - 0.7333904999
        - 1.2666095
        pass: true
        verdict: within the 95 % PI
