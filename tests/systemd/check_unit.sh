#!/usr/bin/env bash
# ctest `systemd_unit`: config/ambd.service passes `systemd-analyze verify` and its
# `systemd-analyze security --offline=true` exposure is at most 3.5; the sysusers.d entry parses.
# verify needs ExecStart's binary to exist, and the unit names the installed one
# (/usr/bin/ambd): the check runs on a copy with the built binary's path put in its place.
# Usage: check_unit.sh BUILT_AMBD CONFIG_DIR
set -euo pipefail
ambd="$1"
config="$2"
unit="$config/ambd.service"
max_exposure=3.5

command -v systemd-analyze >/dev/null || { echo "FAIL: no systemd-analyze (scripts/setup-deps.sh installs systemd)"; exit 1; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# The directives issue 5 asks for, each present.
for d in Type=notify NotifyAccess=main WatchdogSec= Restart=on-failure RestartPreventExitStatus=2 \
         LimitRTPRIO= LimitMEMLOCK=infinity RestrictRealtime=no StateDirectory= LogsDirectory= User=ambd \
         NoNewPrivileges=yes ProtectSystem=strict ProtectHome=yes PrivateTmp=yes; do
  grep -q "^$d" "$unit" || { echo "FAIL: $unit has no $d"; exit 1; }
done
if grep -q '^PrivateNetwork=yes' "$unit"; then echo "FAIL: PrivateNetwork would hide CAN"; exit 1; fi
grep -q "^ExecStart=/usr/bin/ambd " "$unit" || { echo "FAIL: ExecStart is not /usr/bin/ambd"; exit 1; }

sed "s|^ExecStart=/usr/bin/ambd |ExecStart=$ambd |" "$unit" > "$tmp/ambd.service"
# verify exits 0 on mere warnings (an unknown key, say): any output at all is a failure.
if ! out="$(cd "$tmp" && systemd-analyze verify ./ambd.service 2>&1)" || [ -n "$out" ]; then
  echo "FAIL: systemd-analyze verify:"; echo "$out"; exit 1
fi
echo "systemd-analyze verify: clean"

report="$(systemd-analyze security --offline=true "$unit" 2>&1)" || { echo "$report"; exit 1; }
exposure="$(sed -n 's/.*Overall exposure level for ambd.service: \([0-9.]*\).*/\1/p' <<<"$report")"
[ -n "$exposure" ] || { echo "FAIL: no exposure figure in:"; echo "$report"; exit 1; }
echo "systemd-analyze security --offline=true: exposure $exposure (at most $max_exposure)"
if ! awk -v e="$exposure" -v m="$max_exposure" 'BEGIN { exit !(e <= m) }'; then
  echo "$report"; echo "FAIL: exposure $exposure > $max_exposure"; exit 1
fi

# As the package installs it: /usr/lib/sysusers.d/ambd.conf, in an empty root.
mkdir -p "$tmp/root/etc" "$tmp/root/usr/lib/sysusers.d"
cp "$config/ambd-sysusers.conf" "$tmp/root/usr/lib/sysusers.d/ambd.conf"
systemd-sysusers --root="$tmp/root" >/dev/null
grep -q '^ambd:' "$tmp/root/etc/passwd" || { echo "FAIL: sysusers did not create ambd"; exit 1; }
echo "systemd-sysusers: creates user ambd"
