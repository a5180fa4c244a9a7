#!/usr/bin/env python3
"""The README's result rows ("What they give today"), from `ambd simulate` and `ambd analyze`.

Runs the scenarios each row names and writes the table between the README's marker comments;
the paper's and the reference model's columns are their published values, written here. The
full tables are docs/results/ (tools/paper_a_table.py, tools/paper_b_table.py).

usage: tools/readme_results.py [--ambd PATH] [--out README.md] [--check]
--check regenerates in memory and exits 1 with a diff if the committed README differs.
Python 3, standard library only.
"""
import argparse
import os
import sys
import tempfile

import results_common
from paper_b_table import y_excursion_um
from results_common import REPO, SCENARIOS

TOOL = "readme_results.py"
BEGIN = "<!-- result rows: written by tools/readme_results.py from ambd's reports; do not edit -->"
END = "<!-- end of result rows -->"


def scenario(name):
    return os.path.join(SCENARIOS, name)


def triple(values):
    return " / ".join("%.1f" % v for v in values)


def harmonics(report, window, signal):
    h = report["windows"][window]["harmonics_db"][signal]
    return triple(h[o] for o in ("1", "3", "5"))


def loop(figures):
    x = figures["x"]  # the rigs are symmetric: x and y have the same loop
    return "%.1f Hz, %.1f deg, %.2f dB (zone %s)" % (
        x["crossover_hz"], x["phase_margin_deg"], x["peak_s_db"], x["zone"])


def rows(ambd, tmp):
    """(what, scenario files, ambd's figure, the paper's, the reference model's), per row."""
    def run(name):
        return results_common.simulate(ambd, scenario(name), os.path.join(tmp, name), TOOL)

    pid_a = run("paper_a_pid_200hz.json")
    steps = [run("paper_b_pid_step_20um.json"), run("paper_b_pid_step_40um.json")]
    sine = run("paper_b_pid_sine_18um.json")
    figures = [
        ("paper A, PID, 200 Hz: current 1x / 3x / 5x [dB re 1 A]", ["paper_a_pid_200hz.json"],
         harmonics(pid_a, "steady", "i_x"), "-14.8 / -28.6 / -33.3 (simulation)",
         "-14.8 / -28.6 / -33.3"),
        ("paper A, PID, 200 Hz: force 1x / 3x / 5x [dB re 1 N]", ["paper_a_pid_200hz.json"],
         harmonics(pid_a, "steady", "f_x"), "(force axis not in N)", "37.1 / 23.7 / 19.1"),
        ("paper A PID loop: crossover, phase margin, peak sensitivity",
         ["paper_a_pid_200hz.json"],
         loop(results_common.loop_figures(ambd, scenario("paper_a_pid_200hz.json"), TOOL)), "",
         "171 Hz, 39.8 deg, 4.7 dB"),
        ("paper B PID loop", ["paper_b_pid_step_20um.json"],
         loop(results_common.loop_figures(ambd, scenario("paper_b_pid_step_20um.json"), TOOL)),
         "", "86.3 Hz, 33.6 deg, 6.3 dB"),
        ("paper B, PID: y moves for a 20 um / 40 um x step",
         ["paper_b_pid_step_20um.json", "paper_b_pid_step_40um.json"],
         "%.1f / %.1f um" % tuple(y_excursion_um(r) for r in steps),
         "7.6 um (sim.) / 21.3 um (exp.)", "7.8 um / 36 um"),
        ("paper B, PID: y moves for an 18 um x sine (5 Hz)", ["paper_b_pid_sine_18um.json"],
         "%.1f um" % y_excursion_um(sine), "4.9 um (sim.) / 8.4 um (exp.)", "0.02-2.7 um"),
    ]
    return figures, [pid_a, sine] + steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    results_common.add_arguments(ap, os.path.join(REPO, "README.md"))
    args = ap.parse_args()
    ambd = results_common.find_ambd(args.ambd, TOOL)
    with tempfile.TemporaryDirectory() as tmp:
        figures, reports = rows(ambd, tmp)
    results_common.stamp(reports, TOOL)  # one build gave every figure
    table = ["| | scenario | ambd | paper | reference model (`shared/reference/model-check`) |",
             "|---|---|---|---|---|"]
    for what, files, ours, paper, reference in figures:
        table.append("| %s | %s | %s | %s | %s |" % (
            what, ", ".join("`%s`" % f for f in files), ours, paper, reference))
    with open(args.out) as f:
        readme = f.read()
    text = results_common.replace_between(readme, BEGIN, END, "\n".join(table) + "\n",
                                          os.path.relpath(args.out, REPO))
    return results_common.write_or_check(args.out, text, args.check, TOOL)


if __name__ == "__main__":
    sys.exit(main())
