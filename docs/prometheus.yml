# Prometheus scraping a lab of ambd rigs (docs/web-api.md, "GET /metrics"). Each rig's daemon
# serves /metrics on its web.address:web.port; off loopback, reads need the daemon's token
# (web.public_read false by default there): copy each rig's <state_dir>/web-token, mode 0600,
# readable by the prometheus user. Plain HTTP off loopback needs web.allow_plain_http: true.
global:
  scrape_interval: 5s
  scrape_timeout: 2s

scrape_configs:
  - job_name: ambd
    metrics_path: /metrics
    authorization:
      type: Bearer
      credentials_file: /etc/prometheus/ambd-token  # one token for all rigs: or a job per rig
    static_configs:
      - targets: ["rig1.lab:8080", "rig2.lab:8080"]
        labels:
          lab: bearing-test
