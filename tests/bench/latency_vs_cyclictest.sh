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
rate_hz="$(sed -n 's/.*"control_rate_hz": *\([0-9][0-9]*\).*/\1/p' "$config" | head -1)"
[ -n "$prio" ] && [ -n "$rate_hz" ] || { echo "cannot read rt.priority / control_rate_hz of $config"; exit 2; }
interval_us=$((1000000 / rate_hz))
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "machine: $(nproc) CPUs, $(uname -r), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "ambd: $ambd run --config $config --levitate --duration-s $duration_s"
echo "cyclictest: cyclictest -p $prio -i $interval_us -m -q -D ${duration_s}s --default-system --histogram=10000"
echo "(SCHED_FIFO $prio, ${interval_us} us interval, $rounds round(s) of ${duration_s} s each, $mode)"

# ambd's own share of a stall, beside the machine's: its RT thread's minor/major page faults
# and involuntary context switches between 2 s after the start (mlockall and the prefault
# done, levitated) and 1 s before the end, read from /proc while it runs. A SCHED_FIFO thread
# is switched out involuntarily only by something of higher priority (a kernel thread, an
# interrupt's thread, the hypervisor's stall shows as none): page faults are ambd's to remove.
rt_thread_counters() {  # PID -> "minflt majflt nonvoluntary_ctxt_switches" of ambd-rt
  local pid="$1" t
  for t in /proc/"$pid"/task/*; do
    if [ "$(cat "$t/comm" 2>/dev/null)" = ambd-rt ]; then
      # stat fields 10 and 12 are minflt and majflt (after the comm in parentheses).
      local stat flt
      stat="$(cat "$t/stat")"
      flt="$(sed 's/^.*) //' <<<"$stat" | awk '{ print $8, $10 }')"
      echo "$flt $(awk '/^nonvoluntary_ctxt_switches/ { print $2 }' "$t/status")"
      return
    fi
  done
}
steal_ticks() {  # the machine's: time the hypervisor ran something else (all CPUs) [ticks]
  awk '/^cpu / { print $9 }' /proc/stat
}
run_ambd() {
  local steal0
  steal0="$(steal_ticks)"
  "$ambd" run --config "$config" --levitate --duration-s "$duration_s" > "$tmp/ambd.log" 2>&1 &
  local pid=$! before="" after=""
  if [ "$duration_s" -ge 4 ]; then
    sleep 2
    before="$(rt_thread_counters "$pid")"
    sleep $((duration_s - 3))
    after="$(rt_thread_counters "$pid")"
  fi
  wait "$pid"
  echo $(($(steal_ticks) - steal0)) > "$tmp/steal.txt"
  if [ -n "$before" ] && [ -n "$after" ]; then
    paste -d' ' <(tr ' ' '\n' <<<"$after") <(tr ' ' '\n' <<<"$before") |
      awk '{ printf "%d ", $1 - $2 } END { print "" }' > "$tmp/ambd_rt_counters.txt"
  else
    echo "? ? ?" > "$tmp/ambd_rt_counters.txt"
  fi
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
  read -r minflt majflt nivcsw < "$tmp/ambd_rt_counters.txt"
  echo "round $r: ambd p50/p99/max $a us; cyclictest $c us; ambd-rt in steady state:" \
    "$minflt minor + $majflt major page faults, $nivcsw involuntary switches;" \
    "machine steal $(cat "$tmp/steal.txt") ticks ($(getconf CLK_TCK)/s)"
  echo "$a" >> "$tmp/ambd.txt"
  echo "$c" >> "$tmp/cyclictest.txt"
  echo "$a $c" | awk '{ printf "%.3f %.3f %.3f\n", ($4 > 0 ? $1 / $4 : 0), ($5 > 0 ? $2 / $5 : 0), ($6 > 0 ? $3 / $6 : 0) }' >> "$tmp/ratios.txt"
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
if [ "$rounds" -gt 1 ]; then
  # Per round, ambd / cyclictest, so that one stall of the machine decides one round, not all.
  awk '{ for (k = 1; k <= 3; k++) { v[k, NR] = $k; if ($k > worst[k]) worst[k] = $k } }
       function median(k, n,   a, i, j, t) {
         for (i = 1; i <= n; i++) a[i] = v[k, i]
         for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
         return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
       }
       END {
         printf "\nper-round ratio ambd / cyclictest over %d rounds:\n", NR
         printf "%-12s %8s %8s %8s\n", "", "p50", "p99", "max"
         printf "%-12s %8.2f %8.2f %8.2f\n", "median", median(1, NR), median(2, NR), median(3, NR)
         printf "%-12s %8.2f %8.2f %8.2f\n", "worst", worst[1], worst[2], worst[3]
         printf "goal (median p99 and max ratio within 1.2): %s\n", (median(2, NR) <= 1.2 && median(3, NR) <= 1.2) ? "met" : "not met"
       }' "$tmp/ratios.txt"
fi
