#!/usr/bin/env bash
# ctest `package` (label package): builds the Debian package with cpack from the build folder
# (into a scratch folder, so that it races no one's `cpack` there), checks its control fields,
# its file list and its conffiles with dpkg-deb, runs lintian on it (any error fails; warnings are
# listed), then unpacks it into a scratch root (dpkg -x) and runs the installed binary on the
# installed configs from another working directory: the configs' relative paths must resolve
# against their own folders, with nothing of the source tree compiled into the binary.
# Usage: check_deb.sh BUILD_DIR SOURCE_DIR VERSION
set -euo pipefail
build="$1"
src="$2"
version="$3"

fail() { echo "FAIL: $*"; exit 1; }
for tool in cpack dpkg-deb dpkg lintian strings; do
  command -v "$tool" >/dev/null || fail "no $tool (scripts/setup-deps.sh installs it)"
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# --- Build -----------------------------------------------------------------------------------
arch="$(dpkg --print-architecture)"
(cd "$build" && cpack -G DEB --config CPackConfig.cmake -B "$tmp/out" >"$tmp/cpack.log" 2>&1) ||
  { cat "$tmp/cpack.log"; fail "cpack -G DEB"; }
deb="$tmp/out/ambd_${version}_${arch}.deb"
[ -f "$deb" ] || { ls "$tmp/out"; fail "cpack wrote no ambd_${version}_${arch}.deb"; }
echo "built $(basename "$deb") ($(stat -c %s "$deb") bytes)"

# --- Control fields --------------------------------------------------------------------------
field() { dpkg-deb -f "$deb" "$1"; }
[ "$(field Package)" = ambd ] || fail "Package is '$(field Package)'"
[ "$(field Version)" = "$version" ] || fail "Version is '$(field Version)', not $version"
[ "$(field Architecture)" = "$arch" ] || fail "Architecture is '$(field Architecture)'"
for f in Maintainer Section Priority Description Installed-Size; do
  [ -n "$(field "$f")" ] || fail "no $f field"
done
# dpkg-shlibdeps ran: the C and C++ runtimes and libsystemd are among the dependencies, and
# systemd for the maintainer scripts' systemd-sysusers.
depends="$(field Depends)"
for d in libc6 libstdc++6 libsystemd0 systemd; do
  tr ',' '\n' <<<"$depends" | awk '{ print $1 }' | grep -qxF "$d" ||
    fail "Depends has no $d: $depends"
done
echo "control: ambd $version $arch, Depends: $depends"

# --- Files -----------------------------------------------------------------------------------
# "mode owner path" per entry, directories without their trailing slash.
dpkg-deb -c "$deb" | awk '{ p = $6; sub(/^\./, "", p); sub(/\/$/, "", p); print $1, $2, p }' \
  >"$tmp/listing"
cut -d' ' -f3 "$tmp/listing" | sed '/^$/d' | sort >"$tmp/paths"
if awk '$2 != "root/root"' "$tmp/listing" | grep -q .; then
  awk '$2 != "root/root"' "$tmp/listing"; fail "entries not owned by root/root"
fi
grep -q '^-rwxr-xr-x root/root /usr/bin/ambd$' "$tmp/listing" || fail "/usr/bin/ambd is not 0755"

expected=(/usr/bin/ambd /lib/systemd/system/ambd.service /usr/lib/sysusers.d/ambd.conf
          /usr/share/doc/ambd/copyright /usr/share/doc/ambd/changelog.gz
          /etc/ambd/ambd.json /usr/share/ambd/ui/index.html)
# Every shipped config but ambd.json (in /etc/ambd) is in /usr/share/ambd, every file of docs/
# in /usr/share/doc/ambd.
while IFS= read -r f; do expected+=("/usr/share/ambd/$f"); done < <(
  cd "$src/config" && find . -name '*.json' ! -path ./ambd.json | sed 's|^\./||' | sort)
while IFS= read -r f; do expected+=("/usr/share/doc/ambd/$f"); done < <(
  cd "$src/docs" && find . -type f | sed 's|^\./||' | sort)
missing=0
for p in "${expected[@]}"; do
  grep -qxF "$p" "$tmp/paths" || { echo "missing: $p"; missing=1; }
done
[ "$missing" -eq 0 ] || fail "the package lacks the files above"
for d in plants controllers scenarios supervisor scripts; do
  grep -q "^/usr/share/ambd/$d/.*\.json$" "$tmp/paths" || fail "no /usr/share/ambd/$d/*.json"
done
# Nothing outside the places Debian policy gives a package like this one (and their parents).
allowed='^/(etc(/ambd(/.*)?)?|lib(/systemd(/system(/ambd\.service)?)?)?|usr(/bin(/ambd)?|/lib(/sysusers\.d(/ambd\.conf)?)?|/share(/ambd(/.*)?|/doc(/ambd(/.*)?)?)?)?)$'
if grep -vE "$allowed" "$tmp/paths" >"$tmp/stray"; then
  cat "$tmp/stray"
  fail "entries outside /usr/bin, /etc/ambd, /usr/share/{ambd,doc/ambd}, /lib/systemd/system, /usr/lib/sysusers.d"
fi
echo "files: $(grep -c . "$tmp/paths") entries, the ${#expected[@]} expected ones among them"

# --- Control files: conffiles are exactly the files under /etc, the maintainer scripts run -----
dpkg-deb -e "$deb" "$tmp/control"
awk '$1 ~ /^-/ && $3 ~ /^\/etc\// { print $3 }' "$tmp/listing" | sort >"$tmp/etc_files"
sort "$tmp/control/conffiles" >"$tmp/conffiles"
diff -u "$tmp/etc_files" "$tmp/conffiles" >"$tmp/conffiles.diff" ||
  { cat "$tmp/conffiles.diff"; fail "conffiles differ from the files under /etc (- files, + conffiles)"; }
echo "conffiles: $(tr '\n' ' ' <"$tmp/conffiles")"
for s in postinst prerm postrm; do
  [ -x "$tmp/control/$s" ] || fail "no executable $s"
  sh -n "$tmp/control/$s" || fail "$s: syntax error"
done
grep -q 'systemd-sysusers' "$tmp/control/postinst" || fail "postinst does not run systemd-sysusers"
grep -q 'daemon-reload' "$tmp/control/postinst" || fail "postinst does not reload systemd"
if grep -Eq 'systemctl.*(start|enable)|deb-systemd-(invoke|helper).*(start|enable)' \
     "$tmp/control/postinst"; then
  fail "postinst starts or enables ambd.service (it must not: see its comment)"
fi

# --- lintian ---------------------------------------------------------------------------------
# Errors fail; warnings are listed here. Overrides, if ever needed, go in the package with a
# comment giving the reason (none today).
lintian_rc=0
lintian --fail-on error --display-level '>=warning' "$deb" >"$tmp/lintian.log" 2>&1 || lintian_rc=$?
grep -v 'running with root privileges' "$tmp/lintian.log" || true
[ "$lintian_rc" -eq 0 ] || fail "lintian reports errors (exit $lintian_rc)"
if grep -q '^E: ' "$tmp/lintian.log"; then fail "lintian reports errors"; fi
echo "lintian: no errors, $(grep -c '^W: ' "$tmp/lintian.log" || true) warnings"

# --- Installed, from elsewhere ---------------------------------------------------------------
root="$tmp/root"
dpkg -x "$deb" "$root"
mkdir "$tmp/elsewhere"
ambd="$root/usr/bin/ambd"
# The binary knows no source tree: the only source-tree strings in it are the file names of
# assert messages (__FILE__), none a folder a path could resolve against.
if strings "$ambd" | grep -F "$src" | grep -vE '\.(cpp|hpp|h)$' >"$tmp/tree_strings"; then
  cat "$tmp/tree_strings"; fail "the binary carries source-tree paths other than assert file names"
fi
# (&&: set -e does not hold inside a subshell on the left of ||.)
(
  cd "$tmp/elsewhere" &&
    "$ambd" check-config "$root/etc/ambd/ambd.json" &&
    "$ambd" check-config "$root/usr/share/ambd/ambd_compound.json" &&
    "$ambd" simulate "$root/usr/share/ambd/scenarios/levitation_pid.json" --quiet --out report.json
) >"$tmp/run.log" 2>&1 || { cat "$tmp/run.log"; fail "the installed binary on the installed configs"; }
cat "$tmp/run.log"
# And the installed config reads its own folder's files, not the source tree's: without its
# plant file it must fail naming the path under /etc/ambd.
rm "$root/etc/ambd/plants/paper_a.json"
if out="$(cd "$tmp/elsewhere" && "$ambd" check-config "$root/etc/ambd/ambd.json" 2>&1)"; then
  echo "$out"; fail "check-config passed without /etc/ambd/plants/paper_a.json"
fi
grep -qF "$root/etc/ambd/plants/paper_a.json" <<<"$out" || { echo "$out"; fail "the error does not name the missing file"; }
echo "installed: check-config and simulate from $tmp/elsewhere resolve against the configs' folders"
