# Prometheus alert rules for hapfemd (docs/OPERATIONS.md "Dashboard and alerts"). Load with
# rule_files: [hapfem-alerts.yml]; scrape the daemon as job "hapfem" (prometheus-scrape.yml).
# tests/monitoring checks them with promtool (check rules, and test rules on made-up series).
groups:
  - name: hapfem
    rules:
      - alert: HapfemDown
        expr: up{job="hapfem"} == 0
        for: 1m
        labels: {severity: critical}
        annotations:
          summary: "hapfemd on {{ $labels.instance }} does not answer /metrics"

      - alert: HapfemTicksMissed
        # More than 1 % of the ticks due were skipped: the haptic force updates less often.
        expr: >
          rate(hapfem_ticks_missed_total[5m])
            / (rate(hapfem_ticks_run_total[5m]) + rate(hapfem_ticks_missed_total[5m])) > 0.01
        for: 5m
        labels: {severity: warning}
        annotations:
          summary: "hapfemd on {{ $labels.instance }} misses {{ $value | humanizePercentage }} of its ticks"

      - alert: HapfemStepNearThePeriod
        # The p99 step above 0.9 ms leaves no room in a 1 kHz period (docs/PERFORMANCE.md).
        expr: histogram_quantile(0.99, sum by (instance, le) (rate(hapfem_tick_step_seconds_bucket[5m]))) > 0.0009
        for: 10m
        labels: {severity: warning}
        annotations:
          summary: "hapfemd on {{ $labels.instance }}: p99 tick step {{ $value | humanizeDuration }}"

      - alert: HapfemPoseToForceSlow
        # Poses waiting more than 5 ms for their force (p99): the device renders an old model.
        expr: histogram_quantile(0.99, sum by (instance, le) (rate(hapfem_pose_to_force_seconds_bucket[5m]))) > 0.005
        for: 5m
        labels: {severity: warning}
        annotations:
          summary: "hapfemd on {{ $labels.instance }}: p99 pose to force {{ $value | humanizeDuration }}"

      - alert: HapfemSolverReset
        # NaN or a runaway step: the body was reset and forces went through the arming ramp.
        expr: increase(hapfem_solver_resets_total[10m]) > 0
        labels: {severity: warning}
        annotations:
          summary: "hapfemd on {{ $labels.instance }} reset its body {{ $value }} times in 10 min"

      - alert: HapfemProbeLosingPoses
        # A haptic client whose poses are lost on the way (more than 5 % for 2 min).
        expr: >
          rate(hapfem_probe_poses_lost_total[1m])
            / (rate(hapfem_probe_poses_total[1m]) + rate(hapfem_probe_poses_lost_total[1m])) > 0.05
        for: 2m
        labels: {severity: warning}
        annotations:
          summary: "probe {{ $labels.probe }} on {{ $labels.instance }} loses {{ $value | humanizePercentage }} of its poses"

      - alert: HapfemHostileTraffic
        # Datagrams refused for their source's rate, a wrong key or a replay: someone is trying.
        expr: sum by (instance) (rate(hapfem_datagrams_dropped_total{reason=~"rate_limited|unauthenticated|replayed|handshake_limited"}[5m])) > 10
        for: 5m
        labels: {severity: warning}
        annotations:
          summary: "hapfemd on {{ $labels.instance }} refuses {{ $value }} hostile datagrams/s"

      - alert: HapfemLogLinesDropped
        expr: increase(hapfem_log_lines_dropped_total[10m]) > 0
        labels: {severity: info}
        annotations:
          summary: "hapfemd on {{ $labels.instance }} dropped log lines: stderr or the log file does not keep up"

      - alert: HapfemRecordingHasGaps
        expr: increase(hapfem_recording_dropped_total[5m]) > 0
        labels: {severity: warning}
        annotations:
          summary: "hapfemd on {{ $labels.instance }}: the recording has gaps and will not replay"
