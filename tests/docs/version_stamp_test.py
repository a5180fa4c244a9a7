#!/usr/bin/env python3
"""The version stamp is the build's git describe, not a constant: `ambd --version` and the
"ambd_version" of an `ambd simulate` report both equal `git describe --always --dirty` of the
source tree now (the project version outside a git checkout, as cmake/build_version.cmake
falls back). A stamp from an older tree fails too: rebuild after committing or editing.

usage: version_stamp_test.py AMBD SOURCE_DIR PROJECT_VERSION
"""
import json
import os
import subprocess
import sys
import tempfile


def expected_stamp(source_dir, project_version):
    if not os.path.exists(os.path.join(source_dir, ".git")):
        return project_version
    try:
        return subprocess.run(["git", "-C", source_dir, "describe", "--always", "--dirty"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return project_version


def main():
    ambd, source_dir, project_version = sys.argv[1:4]
    want = expected_stamp(source_dir, project_version)
    failures = []
    version = subprocess.run([ambd, "--version"], capture_output=True, text=True).stdout.strip()
    if version != "ambd " + want:
        failures.append("`ambd --version` prints %r, the source tree's describe is %r"
                        % (version, want))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "report.json")
        scenario = os.path.join(source_dir, "config", "scenarios", "levitation_pid.json")
        proc = subprocess.run([ambd, "simulate", scenario, "--out", out, "--quiet"],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            sys.exit("ambd simulate %s failed (%d): %s" % (scenario, proc.returncode,
                                                          proc.stderr))
        with open(out) as f:
            stamp = json.load(f).get("ambd_version")
    if stamp != want:
        failures.append("the report's ambd_version is %r, the source tree's describe is %r"
                        % (stamp, want))
    for f in failures:
        print("version_stamp_test: " + f + " (rebuild if the tree changed since the build)")
    if not failures:
        print("version_stamp_test: ambd --version and the report both say %s" % want)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
