#!/usr/bin/env bash
# Fails if a merge left conflict markers in the sources, configs or docs (it happened once, in
# docs/controller.md, and nothing else noticed). Usage: no_merge_markers.sh REPO_ROOT
set -euo pipefail
root="$1"
marker='^(<{7}|>{7}) |^={7}$'
if grep -rInE "$marker" "$root"/README.md "$root"/docs "$root"/config "$root"/control \
    "$root"/daemon "$root"/supervisor "$root"/tests "$root"/tools "$root"/scripts \
    "$root"/CMakeLists.txt "$root"/CMakePresets.json; then
  echo "conflict markers above" >&2
  exit 1
fi
echo "no conflict markers"
