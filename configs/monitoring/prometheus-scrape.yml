# A Prometheus scrape job for hapfemd: merge into prometheus.yml (docs/OPERATIONS.md
# "Dashboard and alerts"). hapfemd serves /metrics on 127.0.0.1 only: run Prometheus on the same
# host, or an exporter proxy beside it. Each daemon (hapfemd@.service instance) has its port.
global:
  scrape_interval: 5s
rule_files:
  - hapfem-alerts.yml
scrape_configs:
  - job_name: hapfem
    static_configs:
      - targets: ["127.0.0.1:47601"]
