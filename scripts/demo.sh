#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine, builds, and runs the daemon on the built-in
# plant: paper A's bearing plane under the compound controller, levitated, spun up to 60 Hz and
# compensating (config/scripts/compound_run_in.json), until Ctrl-C lands it (or pass
# --duration-s N). Any further arguments go to `ambd run`.
set -euo pipefail
cd "$(dirname "$0")/.."
# AMBD_BINARY=PATH runs that ambd as it is, without set-up or build: the README's demo-log test
# (tools/readme_demo_log.py --check) runs the demo on the build it tests.
ambd="${AMBD_BINARY:-}"
if [ -z "$ambd" ]; then
  scripts/setup-deps.sh
  cmake --preset release >/dev/null
  cmake --build --preset release --target ambd
  ambd=build/release/ambd
fi
exec "$ambd" run --config config/ambd_compound.json \
  --script config/scripts/compound_run_in.json "$@"
