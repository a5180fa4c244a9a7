#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine, builds, and runs ambd on the built-in plant:
# today a simulation of the default scenario, with its summary printed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target ambd
exec build/release/ambd simulate config/scenarios/levitation_pid.json --out build/levitation_pid.report.json "$@"
