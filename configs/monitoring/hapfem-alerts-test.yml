# promtool test rules hapfem-alerts-test.yml: each alert on made-up series (tests/monitoring).
rule_files:
  - hapfem-alerts.yml
evaluation_interval: 1m
tests:
  # 1,000 ticks/s due, 2 % of them missed: HapfemTicksMissed after its 5 minutes.
  - interval: 1m
    input_series:
      - series: 'hapfem_ticks_run_total{instance="a",job="hapfem"}'
        values: '0+58800x20'
      - series: 'hapfem_ticks_missed_total{instance="a",job="hapfem"}'
        values: '0+1200x20'
    alert_rule_test:
      - eval_time: 4m
        alertname: HapfemTicksMissed
        exp_alerts: []
      - eval_time: 15m
        alertname: HapfemTicksMissed
        exp_alerts:
          - exp_labels: {severity: warning, instance: a, job: hapfem}
            exp_annotations: {summary: "hapfemd on a misses 2% of its ticks"}
  # 0.5 % missed: no alert.
  - interval: 1m
    input_series:
      - series: 'hapfem_ticks_run_total{instance="a",job="hapfem"}'
        values: '0+59700x20'
      - series: 'hapfem_ticks_missed_total{instance="a",job="hapfem"}'
        values: '0+300x20'
    alert_rule_test:
      - eval_time: 15m
        alertname: HapfemTicksMissed
        exp_alerts: []
  # A reset: HapfemSolverReset at once.
  - interval: 1m
    input_series:
      - series: 'hapfem_solver_resets_total{instance="a",job="hapfem"}'
        values: '0 0 0 1 1 1'
    alert_rule_test:
      - eval_time: 4m
        alertname: HapfemSolverReset
        exp_alerts:
          - exp_labels: {severity: warning, instance: a, job: hapfem}
            exp_annotations: {summary: "hapfemd on a reset its body 1 times in 10 min"}
  # Every pose answered within 1-1.5 ms (all in the 1.5 ms bucket): no alert; then all of them
  # taking 5-10 ms: HapfemPoseToForceSlow.
  - interval: 1m
    input_series:
      - series: 'hapfem_pose_to_force_seconds_bucket{instance="a",job="hapfem",le="0.001"}'
        values: '0x30'
      - series: 'hapfem_pose_to_force_seconds_bucket{instance="a",job="hapfem",le="0.0015"}'
        values: '0+60000x10 600000x20'
      - series: 'hapfem_pose_to_force_seconds_bucket{instance="a",job="hapfem",le="0.005"}'
        values: '0+60000x10 600000x20'
      - series: 'hapfem_pose_to_force_seconds_bucket{instance="a",job="hapfem",le="0.01"}'
        values: '0+60000x10 600000+60000x20'
      - series: 'hapfem_pose_to_force_seconds_bucket{instance="a",job="hapfem",le="+Inf"}'
        values: '0+60000x10 600000+60000x20'
    alert_rule_test:
      - eval_time: 9m
        alertname: HapfemPoseToForceSlow
        exp_alerts: []
      - eval_time: 25m
        alertname: HapfemPoseToForceSlow
        exp_alerts:
          - exp_labels: {severity: warning, instance: a}
            exp_annotations: {summary: "hapfemd on a: p99 pose to force 9.95ms"}
  # A probe losing a tenth of its poses: HapfemProbeLosingPoses.
  - interval: 1m
    input_series:
      - series: 'hapfem_probe_poses_total{instance="a",job="hapfem",probe="0"}'
        values: '0+54000x10'
      - series: 'hapfem_probe_poses_lost_total{instance="a",job="hapfem",probe="0"}'
        values: '0+6000x10'
    alert_rule_test:
      - eval_time: 8m
        alertname: HapfemProbeLosingPoses
        exp_alerts:
          - exp_labels: {severity: warning, instance: a, job: hapfem, probe: "0"}
            exp_annotations: {summary: "probe 0 on a loses 10% of its poses"}
  # The daemon gone: HapfemDown after a minute.
  - interval: 1m
    input_series:
      - series: 'up{instance="a",job="hapfem"}'
        values: '1 1 0 0 0 0'
    alert_rule_test:
      - eval_time: 5m
        alertname: HapfemDown
        exp_alerts:
          - exp_labels: {severity: critical, instance: a, job: hapfem}
            exp_annotations: {summary: "hapfemd on a does not answer /metrics"}
