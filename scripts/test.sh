#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine, builds with warnings as errors and runs the
# whole test suite. Pass a preset name (default: ci; also dev, asan, tsan).
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-ci}"
scripts/setup-deps.sh
cmake --preset "$preset"
cmake --build --preset "$preset"
ctest --preset "$preset"
if [ "$preset" = ci ]; then
  # The README's first command builds the daemon with the release preset (-O3, where g++ 12
  # warns differently, -Werror): it must build too.
  cmake --preset release >/dev/null
  cmake --build --preset release --target ambd
fi
