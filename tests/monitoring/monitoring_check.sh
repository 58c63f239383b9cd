#!/usr/bin/env bash
# The dashboard and the alert rules (configs/monitoring) hold together with what hapfemd serves:
# promtool checks the rules, runs their unit tests and checks the scrape config; every query of
# the Grafana dashboard parses as PromQL (promtool, as recording rules); and every metric the
# rules and the dashboard name is one a real hapfemd's /metrics lists (127.0.0.1, free ports).
# Usage: monitoring_check.sh SOURCE_DIR HAPFEMD WORK_DIR
set -euo pipefail
. "$(dirname "$0")/../daemon.sh"
source=$1 hapfemd=$2 work=$3
monitoring=$source/configs/monitoring
rm -rf "$work" && mkdir -p "$work"
promtool check rules "$monitoring/hapfem-alerts.yml"
(cd "$monitoring" && promtool test rules hapfem-alerts-test.yml)
promtool check config --syntax-only "$monitoring/prometheus-scrape.yml"

# The dashboard's queries, each as a recording rule ($instance as any instance).
/usr/bin/python3 - "$monitoring/hapfem-dashboard.json" "$work/dashboard-rules.yml" <<'PY'
import json, sys
dashboard = json.load(open(sys.argv[1]))
exprs = [t["expr"] for p in dashboard["panels"] for t in p["targets"]]
with open(sys.argv[2], "w") as out:
    out.write("groups:\n  - name: dashboard\n    rules:\n")
    for i, e in enumerate(exprs):
        out.write(f"      - record: dashboard:query_{i}\n        expr: {json.dumps(e.replace('$instance', '.*'))}\n")
print(f"monitoring_check: {len(dashboard['panels'])} panels, {len(exprs)} queries")
PY
promtool check rules "$work/dashboard-rules.yml"

# The metrics a daemon serves, and those the files name.
start_daemon "$hapfemd" "$source/configs/default.toml" "$work"
/usr/bin/python3 -c "import sys, urllib.request
sys.stdout.write(urllib.request.urlopen('http://127.0.0.1:$daemon_http_port/metrics', timeout=10).read().decode())" \
  >"$work/metrics.txt"
served=$(sed -n 's/^# TYPE \([a-z_0-9]*\) .*/\1/p' "$work/metrics.txt" | sort -u)
named=$(cat "$monitoring/hapfem-alerts.yml" "$monitoring/hapfem-dashboard.json" |
  grep -oE '\b(hapfem|process)_[a-z0-9_]+' | sed -E 's/_(bucket|sum|count)$//' | sort -u)
missing=$(comm -13 <(echo "$served") <(echo "$named"))
if [ -n "$missing" ]; then
  echo "monitoring_check: named in configs/monitoring but not served by hapfemd:" $missing
  exit 1
fi
echo "monitoring_check: $(wc -l <<<"$named") metrics named, all served ($(wc -l <<<"$served") families served)"
