#!/bin/sh
# run_vcan.sh STATIC_BINARY [ARGS...]
# Boots the kernel unpacked by setup_kernel.sh under qemu (TCG: no KVM needed) with a tiny
# initramfs (busybox) that loads the CAN modules, creates the vcan interfaces and runs
# BINARY ARGS in it. Exit status: 0 if BINARY exited 0, else 1.
# The project's copy of ../shared/tools/run-vcan-test.sh (a user's CI has no ../shared), with
# the interfaces socketcan_vcan_test.cpp needs (FD and classic) and sch_plug (a queue that holds
# frames: the test's full send buffer). A static BINARY runs as it is; a dynamic one takes its
# libraries (ldd) into the guest. Needs qemu-system-x86, busybox-static, kmod and cpio
# (scripts/setup-deps.sh).
# Env: KROOT (setup_kernel.sh's output), VCAN_IFS ("NAME:MTU ...", default below; MTU 72 is
# CAN FD, 16 classic only), TIMEOUT (s, default 300), VCAN_LOG (keep the console output),
# VCAN_PAYLOAD (a directory copied to /payload in the guest).
set -eu
[ $# -ge 1 ] && [ -x "$1" ] || { echo "usage: $0 STATIC_BINARY [ARGS...]" >&2; exit 2; }
BIN=$1; shift
KROOT=${KROOT:?KROOT: the directory setup_kernel.sh prints}
KVER=$(ls "$KROOT/boot" | sed -n 's/^vmlinuz-//p' | sort -V | tail -n 1)
MODULES="vcan can-raw sch_plug"
VCAN_IFS=${VCAN_IFS:-"vcan0:72 vcan1:16 vcan2:72 vcan3:72"}
for tool in qemu-system-x86_64 modprobe cpio; do
  command -v "$tool" >/dev/null 2>&1 ||
    { echo "run_vcan: no $tool (scripts/setup-deps.sh installs it)" >&2; exit 2; }
done
[ -x /bin/busybox ] || { echo "run_vcan: no /bin/busybox (busybox-static)" >&2; exit 2; }
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
R=$W/root; mkdir -p "$R/bin" "$R/mod" "$R/proc" "$R/sys" "$R/dev" "$R/tmp"
cp /bin/busybox "$R/bin/busybox"            # its ip adds type vcan
cp "$BIN" "$R/bin/testbin"
# A dynamically linked BINARY (the daemon) takes its libraries along, from this machine (the
# guest runs this machine's glibc then, the kernel is all it shares with Debian's image).
if ldd "$BIN" >/dev/null 2>&1; then
  ldd "$BIN" | awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' | sort -u |
    while read -r lib; do mkdir -p "$R$(dirname "$lib")"; cp -L "$lib" "$R$lib"; done
fi
# VCAN_PAYLOAD: a directory the binary needs (configs), at /payload in the guest.
[ -z "${VCAN_PAYLOAD:-}" ] || cp -r "$VCAN_PAYLOAD" "$R/payload"
# The modules and their dependencies in load order, resolved on the host (kmod's modprobe on
# the unpacked tree), decompressed if the kernel ships them compressed.
n=0
for m in $MODULES; do modprobe -d "$KROOT" -S "$KVER" --show-depends "$m"; done |
  awk '$1 == "insmod" && !seen[$2]++ {print $2}' >"$W/modules"
[ -s "$W/modules" ] || { echo "run_vcan: no modules for $MODULES in $KROOT ($KVER)" >&2; exit 1; }
while read -r ko; do
  n=$((n + 1)); f=$R/mod/$(printf %02d $n).ko
  case $ko in *.xz) xz -dc "$ko" >"$f" ;; *.zst) zstd -qdc "$ko" >"$f" ;;
              *.gz) gzip -dc "$ko" >"$f" ;; *) cp "$ko" "$f" ;; esac
done <"$W/modules"
for a in "$@"; do printf '%s\n' "$a"; done >"$R/args"
cat >"$R/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin; export PATH=/bin
mount -t proc proc /proc; mount -t sysfs sys /sys
mount -t devtmpfs dev /dev; mount -t tmpfs tmp /tmp
for m in /mod/*.ko; do insmod \$m || echo "insmod \$m failed"; done
ip link set lo up
for spec in $VCAN_IFS; do
  i=\${spec%%:*}; mtu=\${spec#*:}
  ip link add dev \$i type vcan && ip link set \$i mtu \$mtu up || echo "vcan \$i failed"
done
set --; while IFS= read -r a; do set -- "\$@" "\$a"; done </args
cd /tmp; /bin/testbin "\$@"; rc=\$?; echo; echo "VCANTEST-RESULT rc=\$rc"
poweroff -f
INIT
chmod +x "$R/init"
(cd "$R" && find . | cpio -o -H newc --quiet | gzip -1) >"$W/initrd.gz"
LOG=${VCAN_LOG:-$W/console.log}
timeout "${TIMEOUT:-300}" qemu-system-x86_64 -accel tcg -m 512 -smp 1 \
  -nodefaults -no-user-config -display none -serial stdio -no-reboot \
  -kernel "$KROOT/boot/vmlinuz-$KVER" -initrd "$W/initrd.gz" \
  -append 'console=ttyS0 quiet panic=-1 mitigations=off' </dev/null | tr -d '\r' | tee "$LOG" || true
rc=$(sed -n 's/^VCANTEST-RESULT rc=\([0-9]*\)$/\1/p' "$LOG" | tail -n 1)
[ "$rc" = 0 ] && { echo "run_vcan: PASS"; exit 0; }
echo "run_vcan: FAIL (guest rc=${rc:-none: no result, see the console above})"; exit 1
