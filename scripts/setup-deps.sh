#!/usr/bin/env bash
# Installs the Debian 12 packages ambd needs to build and test, only those missing,
# and says what it installs. Safe to run again: it does nothing when all are present.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  python3              # tools/*.py (result tables) and the docs tests
  libeigen3-dev        # linear algebra, matrix exponential, FFT (unsupported/Eigen/FFT)
  nlohmann-json3-dev   # config, scenarios, reports
  libcli11-dev         # command-line parsing
  libboost-dev         # Boost.Beast / Asio: the web server (web/)
  libssl-dev           # OpenSSL: the web server's optional TLS (web/)
  openssl              # the openssl CLI: the TLS test makes a self-signed certificate
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libsystemd-dev       # sd_notify: READY/STATUS/WATCHDOG to systemd
  systemd              # systemd-analyze: the test that verifies config/ambd.service
  rt-tests             # cyclictest: tests/bench/latency_vs_cyclictest.sh
  dpkg-dev file        # cpack -G DEB: dpkg-shlibdeps computes the package's dependencies
  lintian              # tests/package/check_deb.sh: the .deb against Debian policy
  qemu-system-x86      # the ctest systemd_vm: boots Debian 12 with systemd as PID 1 (tests/systemd/vm/)
  mmdebstrap           # ... its root fs, from the Debian mirror apt uses here
  e2fsprogs            # ... as an ext4 image (mkfs.ext4 -d)
  busybox-static       # the ctest can_vm: the guest's shell, ip and insmod (tests/can_vm/)
  kmod cpio            # ... the CAN modules' load order (modprobe -d) and the initramfs
  python3-canmatrix    # tests/can: config/rig*.dbc through a standard DBC parser (cantools is not in Debian 12)
  python3-can          # tests/can: the codec's frames read back as a candump log
  python3-prometheus-client  # tests/web/metrics_format_test.py: /metrics through a real parser
  clang-14 libclang-rt-14-dev  # tests/fuzz: libFuzzer (libclang_rt.fuzzer) and its sanitizers
  nodejs               # web/ui: the dashboard's build (esbuild) and its browser test (Playwright)
  chromium             # tests/e2e: the browser the dashboard's test drives, headless
)
# npm for the dashboard's build, unless node came with its own (NodeSource's nodejs package
# bundles npm and conflicts with Debian's).
if ! command -v npm >/dev/null; then packages+=(npm); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq -o DPkg::Lock::Timeout=600
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends -o DPkg::Lock::Timeout=600 "${missing[@]}"
