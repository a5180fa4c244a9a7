#!/bin/sh
# The ctests `can_vm_kernel` and `can_vm` (label can-vm): SocketCanLink on a real kernel CAN
# stack (docs/rig-protocol.md, "Transports").
#   can_vm_test.sh kernel DIR          downloads and unpacks Debian's kernel into DIR, or reuses it
#   can_vm_test.sh run BINARY DIR      boots it (qemu) with vcan and runs BINARY in the guest
# Env: TIMEOUT (the VM run, s, default 300 in run_vcan.sh), VCAN_LOG (keep the console).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
usage="usage: can_vm_test.sh kernel DIR | run BINARY DIR"
case ${1:-} in
  kernel) "$here/setup_kernel.sh" "${2:?$usage}" >/dev/null ;;
  run)
    binary=${2:?$usage}
    KROOT=$("$here/setup_kernel.sh" "${3:?$usage}")
    export KROOT
    t0=$(date +%s)
    status=0
    "$here/run_vcan.sh" "$binary" --gtest_color=no || status=$?
    echo "can_vm: VM run $(($(date +%s) - t0)) s, exit $status"
    exit "$status"
    ;;
  *) echo "$usage" >&2; exit 2 ;;
esac
