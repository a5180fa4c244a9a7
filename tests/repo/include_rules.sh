#!/usr/bin/env bash
# The layout's dependency rule (docs/architecture.md), checked on every #include: a file's
# folder says where it runs and what it may touch. Each room lists the rooms it may include;
# the RT rooms may include neither the JSON library nor file, stream, thread or lock headers,
# and control/ has no clock. The CMake link graph enforces the same rule for symbols; this
# catches a header-only crossing, which the linker cannot see. Usage: include_rules.sh REPO
set -euo pipefail
cd "${1:?usage: include_rules.sh REPO}"

# room: the rooms it may include (besides itself).
declare -A allowed=(
  [control/dsp]=""
  [control/plant]="control/dsp"
  [control/controllers]="control/dsp control/plant"
  [control/design]="control/dsp control/plant control/controllers"
  [supervisor]="control/dsp"
  [daemon/rig]="control/dsp control/plant"
  [daemon/rt]="control/dsp control/plant control/controllers supervisor daemon/rig"
  [daemon/config]="control/dsp control/plant control/controllers control/design supervisor daemon/rig daemon/rt"
  [daemon/records]="control/dsp control/plant control/controllers supervisor daemon/rig daemon/rt daemon/config"
  [daemon/sim]="control/dsp control/plant control/controllers control/design supervisor daemon/rig daemon/rt daemon/config daemon/records"
  [web]="control/dsp control/plant control/controllers supervisor daemon/rig daemon/rt daemon/config daemon/records"
  [daemon/rigsim]="control/dsp control/plant daemon/rig daemon/config"
  [daemon]="control/dsp control/plant control/controllers control/design supervisor daemon/rig daemon/rt daemon/config daemon/records daemon/sim web"
)
rt_rooms="control/dsp control/plant control/controllers supervisor daemon/rig daemon/rt"
# System headers an RT room must not include (the RT thread's rules: no JSON, no files or
# streams, no threads or locks of its own; daemon/rt makes the RT thread, so it may use
# pthread.h, but not <mutex>).
rt_banned='nlohmann/|<filesystem>|<fstream>|<iostream>|<sstream>|<mutex>|<shared_mutex>|<condition_variable>|<thread>|<future>'
control_banned='<chrono>|<ctime>|<time\.h>'

failures=0
for room in "${!allowed[@]}"; do
  for f in "$room"/*.hpp "$room"/*.cpp; do
    [ -e "$f" ] || continue
    while IFS= read -r line; do
      inc=$(sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([^"]+)".*/\1/' <<<"$line")
      target=$(dirname "$inc")
      [ "$target" = "$room" ] && continue
      ok=0
      for a in ${allowed[$room]}; do [ "$target" = "$a" ] && ok=1; done
      if [ $ok -eq 0 ]; then
        echo "$f: includes \"$inc\": $room may include only: $room ${allowed[$room]}"
        failures=$((failures + 1))
      fi
    done < <(grep -E '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$f" || true)
    for rt in $rt_rooms; do
      if [ "$room" = "$rt" ] && grep -nE "^[[:space:]]*#[[:space:]]*include[[:space:]]*($rt_banned)" "$f"; then
        echo "$f: an RT room ($room) includes a header the RT thread may not use"
        failures=$((failures + 1))
      fi
    done
    case "$room" in control/*)
      if grep -nE "^[[:space:]]*#[[:space:]]*include[[:space:]]*($control_banned)" "$f"; then
        echo "$f: control/ has no clock (inject time)"
        failures=$((failures + 1))
      fi ;;
    esac
  done
done
# web/ reaches the RT loop only through its channels (the command queue, the status snapshot):
# it may not construct or call the loop object, so it names no RtLoop.
if grep -nE '\bRtLoop\b' web/*.hpp web/*.cpp 2>/dev/null; then
  echo "web/: names the RT loop object (reach it through the channels only)"
  failures=$((failures + 1))
fi
# Every source folder is a room with a rule (a new folder needs one here and in CMakeLists).
while IFS= read -r dir; do
  [ -n "${allowed[$dir]+x}" ] || { echo "$dir: a folder of sources with no include rule"; failures=$((failures + 1)); }
done < <(find control supervisor daemon web -name '*.[ch]pp' -printf '%h\n' | sort -u)

if [ $failures -ne 0 ]; then
  echo "include_rules: $failures crossing(s)"
  exit 1
fi
echo "include_rules: every include of ${#allowed[@]} rooms within its rule"
