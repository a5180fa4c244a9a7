#!/usr/bin/env python3
"""The README's demo log: real output of `scripts/demo.sh --duration-s 9`.

Runs the demo (the release build, as the README's first command does; with --ambd that binary
instead, through demo.sh's AMBD_BINARY) with fresh log and state directories, so that it logs a
first start in a new checkout, and writes its log between the README's marker comments. The
directories are printed as the demo's defaults, var/log and var/lib. Left out: what depends on
the machine's load or repeats the log (overrun warnings and alarms, the script's echo of each
command, the state mirror, the command replies, the web server's lines: its port may be taken
by another daemon); ODD_ONES_OUT below says which lines.

--check runs the demo and compares its lines with the README's by shape: the same sequence of
message kinds, every number replaced by '#' (the rt thread's set-up and the closing status
line by their kind alone, since they depend on the machine's privileges), and exits 1 with a
diff where they differ.

usage: tools/readme_demo_log.py [--ambd PATH] [--out README.md] [--check]
Python 3, standard library only.
"""
import argparse
import difflib
import os
import re
import subprocess
import sys
import tempfile

import results_common
from results_common import REPO

TOOL = "readme_demo_log.py"
BEGIN = "<!-- demo log: written by tools/readme_demo_log.py from scripts/demo.sh; do not edit -->"
END = "<!-- end of demo log -->"
DURATION_S = "9"
ODD_ONES_OUT = re.compile(r"ambd: (t=\S+ s: overrun by |t=\S+ s alarm_(raised|cleared) in \S+:"
                          r" overrun|script: |state \S+$|command command \d+ |web: )")
RT_SETUP = re.compile(r"ambd: (rt thread: |rt set-up refused: |running WITHOUT real-time|"
                      r"\S+ rig without real time)")


def demo_log(ambd):
    """The demo's log lines (stderr), the odd ones out dropped, the directories as var/."""
    with tempfile.TemporaryDirectory() as tmp:
        logs, state = os.path.join(tmp, "log"), os.path.join(tmp, "lib")
        env = dict(os.environ)
        if ambd:
            env["AMBD_BINARY"] = ambd
        proc = subprocess.run([os.path.join(REPO, "scripts", "demo.sh"), "--duration-s",
                               DURATION_S, "--log-dir", logs, "--state-dir", state],
                              capture_output=True, text=True, cwd=REPO, env=env)
    if proc.returncode != 0:
        sys.exit("%s: scripts/demo.sh failed (%d):\n%s%s" % (TOOL, proc.returncode, proc.stdout,
                                                           proc.stderr))
    lines = [l.replace(logs, "var/log").replace(state, "var/lib")
             for l in proc.stderr.splitlines() if l.startswith("<")]
    return [l for l in lines if not ODD_ONES_OUT.search(l)]


def shape(lines):
    """Each line's message kind: its priority, then its text with numbers as '#'; the rt
    thread's set-up (one line, or one per refusal) as one kind; the closing status line up to
    its state."""
    kinds = []
    for l in lines:
        priority, _, text = l.partition("ambd: ")
        if RT_SETUP.search(l):
            kind = "(rt thread set-up)"
            if kinds and kinds[-1] == kind:
                continue
        elif text.startswith("stopped: state "):
            kind = priority + "ambd: " + text.split(",")[0]
        else:
            kind = priority + "ambd: " + re.sub(r"\d+(\.\d+)?", "#", text)
        kinds.append(kind)
    return kinds


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    results_common.add_arguments(ap, os.path.join(REPO, "README.md"))
    args = ap.parse_args()
    ambd = results_common.find_ambd(args.ambd, TOOL) if (args.ambd or args.check) else None
    lines = demo_log(ambd)
    with open(args.out) as f:
        readme = f.read()
    rel = os.path.relpath(args.out, REPO)
    if not args.check:
        block = "```\n" + "\n".join(lines) + "\n```\n"
        return results_common.write_or_check(
            args.out, results_common.replace_between(readme, BEGIN, END, block, rel), False, TOOL)
    i, j = results_common.marked_span(readme, BEGIN, END, rel)
    committed = [l for l in readme[i:j].splitlines() if l.startswith("<")]
    want, got = shape(committed), shape(lines)
    if want == got:
        print("%s: the demo logs the %d kinds of line of %s's log" % (TOOL, len(got), rel))
        return 0
    sys.stdout.writelines(l + "\n" for l in difflib.unified_diff(
        want, got, "%s demo log (committed)" % rel, "the demo now", lineterm=""))
    print("%s: the demo's log differs from %s's: regenerate it with `python3 %s`"
          % (TOOL, rel, os.path.relpath(sys.argv[0], REPO)))
    return 1


if __name__ == "__main__":
    sys.exit(main())
