#!/bin/sh
# setup_kernel.sh DIR
# The kernel the ctest can_vm boots: Debian 12's linux-image package (the one linux-image-amd64
# depends on; it ships can, can-raw, vcan and sch_plug as modules), downloaded with apt from the
# mirror apt on this machine uses and unpacked into DIR/root with its module index built. Not
# installed on this machine: only unpacked. Prints the KROOT for run_vcan.sh.
# The project's copy of ../shared/tools/vcan-kernel-setup.sh (a user's CI has no ../shared): it
# installs nothing itself (scripts/setup-deps.sh installs qemu-system-x86, busybox-static, kmod
# and cpio). ~70 MB once, a few seconds to unpack; a second run reuses DIR (flock: one at a time).
set -eu
DIR=${1:?usage: setup_kernel.sh DIR}
for tool in apt-get apt-cache dpkg-deb depmod; do
  command -v "$tool" >/dev/null 2>&1 ||
    { echo "setup_kernel: no $tool (scripts/setup-deps.sh installs kmod)" >&2; exit 2; }
done
mkdir -p "$DIR"; DIR=$(cd "$DIR" && pwd)
exec 9>"$DIR/.lock"; flock 9                 # one download at a time; a waiting one reuses it
if ! ls "$DIR"/root/boot/vmlinuz-* >/dev/null 2>&1; then
  image_package() {
    apt-cache depends linux-image-amd64 2>/dev/null |
      awk '/Depends: linux-image-[0-9]/ {print $2; exit}'
  }
  pkg=$(image_package)
  [ -n "$pkg" ] || { apt-get update >&2; pkg=$(image_package); }
  [ -n "$pkg" ] || { echo "setup_kernel: apt knows no linux-image-amd64 (a Debian source?)" >&2; exit 1; }
  echo "setup_kernel: downloading $pkg (~70 MB) into $DIR" >&2
  rm -rf "$DIR/download" "$DIR/root.new"
  mkdir -p "$DIR/download"
  (cd "$DIR/download" && apt-get download "$pkg" >&2)
  dpkg-deb -x "$DIR"/download/"$pkg"_*.deb "$DIR/root.new"
  rm -rf "$DIR/download" "$DIR/root"
  mv "$DIR/root.new" "$DIR/root"             # complete or absent: an interrupted run redoes it
fi
KVER=$(ls "$DIR/root/boot" | sed -n 's/^vmlinuz-//p' | sort -V | tail -n 1)
[ -f "$DIR/root/lib/modules/$KVER/modules.dep" ] || depmod -b "$DIR/root" "$KVER"
echo "$DIR/root"
