#!/usr/bin/python3
"""GET /metrics through a real Prometheus parser (Debian's python3-prometheus-client): the
daemon on the sim rig, levitated over the API, scraped twice. Every family parses with its
type; the wake-up latency histogram's buckets are cumulative, end in +Inf equal to _count,
and count the periods; the state family has exactly one 1 (levitated); the counters move on
between scrapes; the API's answers are counted by code (the 404 this test asks for).

usage: metrics_format_test.py AMBD_BINARY CONFIG"""
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

from prometheus_client.parser import text_string_to_metric_families


def fail(why):
    print("FAIL: " + why)
    sys.exit(1)


def get(port, path, token=None, body=None):
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=body)
    if token:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=5) as r:
            return r.status, r.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode()


def families(port):
    status, text = get(port, "/metrics")
    if status != 200:
        fail(f"/metrics answered {status}")
    fams = {f.name: f for f in text_string_to_metric_families(text)}
    declared = re.findall(r"^# TYPE (\S+) (\S+)$", text, re.M)
    if len(declared) != len(fams):
        fail(f"{len(declared)} TYPE lines but {len(fams)} families parsed")
    return fams


def value(fams, name, **labels):
    """The sample called name (a counter's family drops its _total) with labels."""
    for f in fams.values():
        for s in f.samples:
            if s.name == name and all(s.labels.get(k) == v for k, v in labels.items()):
                return s.value
    fail(f"no sample {name}{labels}")


def check_histogram(fams):
    h = fams.get("ambd_wakeup_latency_seconds")
    if h is None or h.type != "histogram":
        fail("ambd_wakeup_latency_seconds is not a histogram")
    buckets = [(float(s.labels["le"]), s.value) for s in h.samples if s.name.endswith("_bucket")]
    if buckets[-1][0] != float("inf"):
        fail("the last bucket is not +Inf")
    if any(b[1] > c[1] for b, c in zip(buckets, buckets[1:])) or any(
        b[0] >= c[0] for b, c in zip(buckets, buckets[1:])
    ):
        fail(f"buckets not cumulative in ascending le: {buckets}")
    count = [s.value for s in h.samples if s.name.endswith("_count")][0]
    total = [s.value for s in h.samples if s.name.endswith("_sum")][0]
    if buckets[-1][1] != count or count <= 0 or total <= 0:
        fail(f"+Inf {buckets[-1][1]} != _count {count}, or nothing counted (sum {total})")
    return count


def main():
    ambd, config = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory(prefix="ambd_metrics_") as d:
        out = open(os.path.join(d, "out.txt"), "w+")
        p = subprocess.Popen(
            [ambd, "run", "--config", config, "--web-port", "0", "--duration-s", "30",
             "--log-dir", os.path.join(d, "log"), "--state-dir", os.path.join(d, "state")],
            stdout=out, stderr=subprocess.STDOUT)
        try:
            port = None
            for _ in range(200):
                time.sleep(0.05)
                m = re.search(r"listening on http://127\.0\.0\.1:(\d+)", open(out.name).read())
                if m:
                    port = int(m.group(1))
                    break
            if port is None:
                fail("the daemon did not listen: " + open(out.name).read())
            token = open(os.path.join(d, "state", "web-token")).read().split()[0]
            first = families(port)
            periods_1 = value(first, "ambd_periods_total")
            status, body = get(port, "/api/v1/commands", token, b'{"command": "levitate"}')
            if status != 202:
                fail(f"levitate: {status} {body}")
            for _ in range(100):
                if json.loads(get(port, "/api/v1/status")[1])["state"] == "levitated":
                    break
                time.sleep(0.05)
            if get(port, "/api/v1/no-such-thing")[0] != 404:
                fail("no 404")
            fams = families(port)
            for name, f in fams.items():
                if not name.startswith("ambd_") or f.type not in ("gauge", "counter", "histogram"):
                    fail(f"family {name} of type {f.type}")
            count = check_histogram(fams)
            periods = value(fams, "ambd_periods_total")
            if not periods > periods_1 or abs(count - periods) > 0.01 * periods + 200:
                fail(f"periods {periods_1} -> {periods}, histogram count {count}")
            ones = [s.labels["state"] for s in fams["ambd_state"].samples if s.value == 1]
            if ones != ["levitated"]:
                fail(f"ambd_state ones: {ones}")
            if value(fams, "ambd_coils_on") != 1 or value(fams, "ambd_commands_taken_total") != 1:
                fail("coils or commands_taken")
            if value(fams, "ambd_web_responses_total", code="404") < 1:
                fail("the 404 is not counted")
            if value(fams, "ambd_web_responses_total", code="202") != 1:
                fail("the 202 is not counted once")
            if value(fams, "ambd_web_sessions") < 1:
                fail("no web session while scraping")
            axes = {s.labels["axis"] for s in fams["ambd_displacement_meters"].samples}
            if axes != {"x", "y"}:
                fail(f"displacement axes {axes}")
            print(f"ok: {len(fams)} families, {int(count)} periods in the latency histogram")
        finally:
            p.send_signal(signal.SIGTERM)
            code = p.wait(timeout=30)
        if code != 0:
            fail(f"the daemon exited {code}: " + open(out.name).read())


main()
