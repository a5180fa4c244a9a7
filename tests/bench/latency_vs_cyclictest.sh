#!/usr/bin/env bash
# The RT loop's wake-up latency beside cyclictest's (Debian's rt-tests), on this machine, in this
# script: `ambd run` on the sim rig (levitated) at the config's rate and SCHED_FIFO priority,
# then cyclictest at the same priority and interval (one thread, mlockall, clock_nanosleep;
# --default-system: it leaves /dev/cpu_dma_latency alone, as ambd does), ROUNDS times in turn
# (MODE=sequential), or both at once (MODE=concurrent: each sees the same machine stalls, and
# they can delay each other by a few us when both wake on one CPU). Prints p50/p99/max of both and the ratios ambd / cyclictest; the goal
# is p99 and max within 1.2x. Both figures are wake-up minus deadline, in 1 us bins, and the
# quantiles are read the same way (the upper edge of the bin that holds rank floor(q (n-1)) + 1).
#
# Usage: tests/bench/latency_vs_cyclictest.sh [AMBD_BINARY]
#   (default build/release/ambd, else build/ci/ambd)
# Environment: DURATION_S (each run, default 20), ROUNDS (default 1), MODE (sequential or
#   concurrent, default sequential), CONFIG (default config/ambd.json). Needs SCHED_FIFO (root, or RLIMIT_RTPRIO) for a meaningful comparison.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
ambd="${1:-}"
if [ -z "$ambd" ]; then
  for b in "$root/build/release/ambd" "$root/build/ci/ambd"; do
    if [ -x "$b" ]; then ambd="$b"; break; fi
  done
fi
[ -x "$ambd" ] || { echo "no ambd binary (build it, or pass its path)"; exit 2; }
command -v cyclictest >/dev/null || { echo "no cyclictest (scripts/setup-deps.sh installs rt-tests)"; exit 2; }
config="${CONFIG:-$root/config/ambd.json}"
duration_s="${DURATION_S:-20}"
rounds="${ROUNDS:-1}"
mode="${MODE:-sequential}"
case "$mode" in sequential | concurrent) ;; *) echo "MODE is sequential or concurrent"; exit 2 ;; esac

prio="$(sed -n 's/.*"priority": *\([0-9][0-9]*\).*/\1/p' "$config" | head -1)"
rate_hz="$(sed -n 's/.*"rate_hz": *\([0-9][0-9]*\).*/\1/p' "$config" | head -1)"
[ -n "$prio" ] && [ -n "$rate_hz" ] || { echo "cannot read rt.priority / rt.rate_hz of $config"; exit 2; }
interval_us=$((1000000 / rate_hz))
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "machine: $(nproc) CPUs, $(uname -r), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "ambd: $ambd run --config $config --levitate --duration-s $duration_s"
echo "cyclictest: cyclictest -p $prio -i $interval_us -m -q -D ${duration_s}s --default-system --histogram=10000"
echo "(SCHED_FIFO $prio, ${interval_us} us interval, $rounds round(s) of ${duration_s} s each, $mode)"

run_ambd() {
  "$ambd" run --config "$config" --levitate --duration-s "$duration_s" > "$tmp/ambd.log" 2>&1
}
run_cyclictest() {
  cyclictest -p "$prio" -i "$interval_us" -m -q -D "${duration_s}s" --default-system \
    --histogram=10000 > "$tmp/cyclictest.log" 2>&1
}

# "p50 p99 max" [us] of ambd's final status line.
ambd_figures() {
  local line
  line="$(grep 'stopped: ' "$tmp/ambd.log" | tail -1)"
  if ! grep -q 'SCHED_FIFO' <<<"$line"; then
    echo "warning: ambd ran without SCHED_FIFO: $line" >&2
  fi
  sed -n 's/.*wake-up latency p50 \([0-9]*\) us p99 \([0-9]*\) us max \([0-9]*\) us.*/\1 \2 \3/p' <<<"$line"
}

# "p50 p99 max" [us] of one cyclictest thread, from its histogram.
cyclictest_figures() {
  awk '
    /^[0-9]+[ \t]+[0-9]+/ { n[$1 + 0] = $2 + 0; total += $2; if ($1 + 0 > top) top = $1 + 0; next }
    /^# Max Latencies:/ { max = $4 + 0 }
    /^# Histogram Overflows:/ { over = $4 + 0 }
    function q(p,   rank, seen, b) {
      rank = int(p * (total + over - 1)) + 1; seen = 0
      for (b = 0; b <= top; b++) { seen += n[b]; if (seen >= rank) return b + 1 }
      return max
    }
    END { print q(0.5), q(0.99), max }
  ' "$tmp/cyclictest.log"
}

: > "$tmp/ambd.txt"
: > "$tmp/cyclictest.txt"
for ((r = 1; r <= rounds; r++)); do
  if [ "$mode" = concurrent ]; then
    run_cyclictest &
    ct_pid=$!
    run_ambd
    wait "$ct_pid"
  else
    run_ambd
    run_cyclictest
  fi
  a="$(ambd_figures)"
  c="$(cyclictest_figures)"
  [ -n "$a" ] || { echo "no latency line from ambd:"; cat "$tmp/ambd.log"; exit 1; }
  echo "round $r: ambd p50/p99/max $a us; cyclictest $c us"
  echo "$a" >> "$tmp/ambd.txt"
  echo "$c" >> "$tmp/cyclictest.txt"
done

# Over rounds: the median of each p50 and p99, the worst max.
summary() {
  awk '{ p50[NR] = $1; p99[NR] = $2; if ($3 > max) max = $3 }
       function median(a, n,   i, j, t) {
         for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
         return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
       }
       END { print median(p50, NR), median(p99, NR), max }' "$1"
}
read -r a50 a99 amax <<<"$(summary "$tmp/ambd.txt")"
read -r c50 c99 cmax <<<"$(summary "$tmp/cyclictest.txt")"
awk -v a50="$a50" -v a99="$a99" -v amax="$amax" -v c50="$c50" -v c99="$c99" -v cmax="$cmax" '
  function ratio(a, c) { return c > 0 ? sprintf("%.2f", a / c) : "inf" }
  BEGIN {
    printf "\n%-12s %8s %8s %8s\n", "wake-up [us]", "p50", "p99", "max"
    printf "%-12s %8s %8s %8s\n", "ambd", a50, a99, amax
    printf "%-12s %8s %8s %8s\n", "cyclictest", c50, c99, cmax
    printf "%-12s %8s %8s %8s\n", "ratio", ratio(a50, c50), ratio(a99, c99), ratio(amax, cmax)
    ok = c99 > 0 && cmax > 0 && a99 / c99 <= 1.2 && amax / cmax <= 1.2
    printf "goal (p99 and max within 1.2x of cyclictest): %s\n", ok ? "met" : "not met"
  }'
