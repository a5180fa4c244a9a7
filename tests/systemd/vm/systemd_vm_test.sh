#!/usr/bin/env bash
# The ctests `systemd_vm_image` and `systemd_vm` (label systemd-vm): config/ambd.service under a
# real systemd (docs/daemon.md, "Under a real systemd").
#   systemd_vm_test.sh image VM_DIR       builds the Debian 12 VM image into VM_DIR, or reuses it
#   systemd_vm_test.sh run BUILD_DIR VM_DIR   packs the build's .deb (cpack -G DEB; the ambd
#       target built), boots the VM with it and runs service_checks.sh there
# Needs root (the image build: mmdebstrap, chroot) and, for the first image, a Debian mirror;
# without root it exits 77 (ctest: skipped). Env: TIMEOUT (the VM run, s, default 600) and the
# SYSTEMD_VM_* settings of setup_image.sh and run_vm.sh.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
usage="usage: systemd_vm_test.sh image VM_DIR | run BUILD_DIR VM_DIR"
mode=${1:?$usage}
if [ "$(id -u)" != 0 ]; then
  echo "SKIP: the VM image is built as root (mmdebstrap --mode=root); run the suite as root"
  exit 77
fi
image() {
  local t0 dir
  t0=$(date +%s)
  dir=$("$here/setup_image.sh" "$1")
  echo "systemd_vm: image $dir ($(($(date +%s) - t0)) s)" >&2
  echo "$dir"
}

case $mode in
  image) image "${2:?$usage}" >/dev/null ;;
  run)
    build=$(cd "${2:?$usage}" && pwd)
    VMDIR=$(image "${3:?$usage}")
    payload=$build/systemd-vm-payload
    rm -rf "$payload"
    mkdir -p "$payload"
    # The Debian package, as a user installs it (packaging/package.cmake); its own folder, so
    # that another cpack in this build (tests/package) does not share its scratch files.
    rm -rf "$build/systemd-vm-cpack"
    (cd "$build" && cpack -G DEB --config CPackConfig.cmake -B "$build/systemd-vm-cpack" >/dev/null)
    cp "$build"/systemd-vm-cpack/ambd_*.deb "$payload/"
    cp "$here/service_checks.sh" "$payload/"
    export VMDIR
    export SYSTEMD_VM_LOG=$build/systemd-vm-console.log
    t1=$(date +%s)
    status=0
    "$here/run_vm.sh" "$payload" service_checks.sh || status=$?
    echo "systemd_vm: VM run $(($(date +%s) - t1)) s, exit $status (console: $SYSTEMD_VM_LOG)"
    exit "$status"
    ;;
  *) echo "$usage" >&2; exit 2 ;;
esac
