"""What the generators of committed results share: the ambd binary, `ambd simulate` and
`ambd analyze`, the version stamp, and writing a generated text or (--check) comparing it with
the committed one, so that a figure in the docs cannot drift from what the code gives.

Python 3, standard library only.
"""
import difflib
import json
import os
import re
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = os.path.join("config", "scenarios")

# The stamp a generated file carries: the reports' "ambd_version" (the build's git describe).
# --check compares every figure but not the stamp, which names the build that last wrote the
# file and so changes with every commit.
STAMP_FORMAT = "ambd build %s"
STAMP_PATTERN = re.compile(r"ambd build [0-9A-Za-z.+~_-]+")


def add_arguments(ap, default_out):
    """--ambd, --out and --check, the same in every generator."""
    ap.add_argument("--ambd", help="the ambd binary (default: build/release/ambd, else build/ci)")
    ap.add_argument("--out", default=default_out, help="the generated file")
    ap.add_argument("--check", action="store_true",
                    help="regenerate in memory and compare with --out: print a unified diff and"
                         " exit 1 on any difference, write nothing")


def find_ambd(explicit, tool):
    candidates = [explicit] if explicit else [
        os.path.join(REPO, "build", "release", "ambd"), os.path.join(REPO, "build", "ci", "ambd")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    sys.exit("%s: no ambd binary (build it, or pass --ambd)" % tool)


def simulate(ambd, scenario, out, tool, allow_diverged=False):
    """The report of `ambd simulate SCENARIO --out OUT` (scenario relative to the repository);
    exits naming the scenario if ambd refuses it or (unless allow_diverged) the run diverges."""
    proc = subprocess.run([ambd, "simulate", os.path.join(REPO, scenario), "--out", out,
                           "--quiet"], capture_output=True, text=True, cwd=REPO)
    if proc.returncode not in ((0, 1) if allow_diverged else (0,)) or not os.path.exists(out):
        sys.exit("%s: ambd simulate %s failed (%d): %s" % (tool, scenario, proc.returncode,
                                                          proc.stdout + proc.stderr))
    with open(out) as f:
        report = json.load(f)
    if not report["ok"] and not allow_diverged:
        sys.exit("%s: %s diverged: %s" % (tool, scenario, report.get("reason")))
    return report


def loop_figures(ambd, scenario, tool):
    """`ambd analyze SCENARIO`: {axis: {crossover_hz, phase_margin_deg, peak_s_db, zone}}."""
    proc = subprocess.run([ambd, "analyze", os.path.join(REPO, scenario)], capture_output=True,
                          text=True, cwd=REPO)
    if proc.returncode != 0:
        sys.exit("%s: ambd analyze %s failed (%d): %s" % (tool, scenario, proc.returncode,
                                                         proc.stdout + proc.stderr))
    lines = proc.stdout.splitlines()
    header = next((i for i, l in enumerate(lines) if l.startswith("axis ")), None)
    if header is None or "crossover [Hz]" not in lines[header]:
        sys.exit("%s: ambd analyze %s: no loop-figure table in:\n%s" % (tool, scenario,
                                                                        proc.stdout))
    figures = {}
    for line in lines[header + 1:]:
        f = line.split()
        if len(f) < 6:
            break
        figures[f[0]] = {"crossover_hz": float(f[1]), "phase_margin_deg": float(f[2]),
                         "peak_s_db": float(f[3]), "zone": f[5]}
    return figures


def stamp(reports, tool):
    """The one build that produced every report, as the generated files print it."""
    versions = {r.get("ambd_version") for r in reports}
    if len(versions) != 1 or None in versions:
        sys.exit("%s: the reports name %s builds, not one" % (tool, sorted(map(str, versions))))
    return STAMP_FORMAT % versions.pop()


def _without_stamp(text):
    return STAMP_PATTERN.sub(STAMP_FORMAT % "*", text)


def write_or_check(path, text, check, tool):
    """Writes TEXT to PATH; with check, compares it with PATH instead (the stamp aside) and
    returns 1 after printing a unified diff if they differ. Returns 0 otherwise."""
    rel = os.path.relpath(path, REPO)
    if not check:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)
        print("%s: wrote %s" % (tool, rel))
        return 0
    try:
        with open(path) as f:
            committed = f.read()
    except OSError as e:
        print("%s: cannot read %s: %s" % (tool, rel, e))
        return 1
    a, b = _without_stamp(committed), _without_stamp(text)
    if a == b:
        print("%s: %s matches what the code gives" % (tool, rel))
        return 0
    sys.stdout.writelines(difflib.unified_diff(
        a.splitlines(keepends=True), b.splitlines(keepends=True),
        "%s (committed)" % rel, "%s (what the code gives now)" % rel))
    print("%s: %s is stale: regenerate it with `python3 %s` and commit it"
          % (tool, rel, os.path.relpath(sys.argv[0], REPO)))
    return 1


def marked_span(text, begin, end, where):
    """(start, stop) of what lies between the marker lines BEGIN and END in TEXT."""
    i, j = text.find(begin), text.find(end)
    if i < 0 or j < i:
        sys.exit("%s: no %r ... %r markers" % (where, begin, end))
    return i + len(begin) + 1, j


def replace_between(text, begin, end, block, where):
    """TEXT with the lines between the marker lines BEGIN and END replaced by BLOCK."""
    i, j = marked_span(text, begin, end, where)
    return text[:i] + block + text[j:]
