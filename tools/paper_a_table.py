#!/usr/bin/env python3
"""Paper A's harmonic-suppression results, reproduced with `ambd simulate`.

Runs the paper A scenarios of config/scenarios with the built ambd, reads their JSON reports
and writes docs/results/paper_a.md: current and force harmonics (1x/3x/5x) beside the paper's,
reductions against PID only, convergence times, robustness and model C. Every number in the
tables comes from a report of this run; only the paper's own values are written here.

usage: tools/paper_a_table.py [--ambd PATH] [--out docs/results/paper_a.md] [--check]
--check regenerates in memory and exits 1 with a diff if the committed file differs.
Python 3, standard library only.
"""
import argparse
import json
import os
import sys
import tempfile

import results_common
from results_common import REPO

TOOL = "paper_a_table.py"
ORDERS = ("1", "3", "5")
GOAL_DB = 40.0       # each force harmonic at least this far below PID only
SETTLE_DB = 3.0      # "converged": the level stays within this of its final level
DEADLINE_S = 0.5     # ... this long after compensation is switched on
RAMP_GOAL_DB = 30.0  # on the 50 -> 300 Hz ramp: every window at least this far below PID only
# The generalized notch filter is a pure integrator at each harmonic: in the noise-free linear
# model it cancels a harmonic down to the double-precision floor (about -300 dB). Levels below
# SHOW_FLOOR_DB are shown as such, and a final level below SETTLE_FLOOR_DB counts as that for
# "within SETTLE_DB of final" (a floor no physical rig reaches; the existing rows are above it).
SHOW_FLOOR_DB = -150.0
SETTLE_FLOOR_DB = -100.0

# Paper A (Li et al. 2024), Figs. 10-11 and Tables 2-3, in dB of an unstated reference (its
# force axis is not in N: model-check/REPORT.md A4). Compare reductions, not levels.
PAPER = {
    200: {
        "current": {
            "sim": {"none": (-14.8, -28.6, -33.3), "rc": (-40.7, -49.8, -53.3),
                    "proposed": (-22.1, None, None)},
            "exp": {"none": (-16.6, -30.5, -34.5), "rc": (-42.6, -48.7, -52.3),
                    "proposed": (-22.9, None, None)},
        },
        "force": {
            "sim": {"none": (-15.9, -23.3, -29.1), "rc": (-25.4, -49.1, -48.5)},
            "exp": {"none": (-18.2, -25.8, -30.6), "rc": (-22.8, -47.2, -50.0),
                    "proposed": (-43.3, -46.2, -47.6)},
        },
    },
    250: {
        "force": {
            "exp": {"none": (-16.1, -23.3, -30.0), "rc": (-23.7, -48.7, -50.7),
                    "proposed": (-42.6, -46.1, -48.2)},
        },
    },
}


def levels(report, window, signal):
    h = report["windows"][window]["harmonics_db"][signal]
    return tuple(h[o] for o in ORDERS)


def series(report, prefix="conv_"):
    ws = [w for n, w in report["windows"].items() if n.startswith(prefix)]
    return sorted(ws, key=lambda w: w["from_s"])


def enable_time(report):
    for e in report["events"]:
        if e["type"] == "command" and e["command"] == "enable_compensation":
            return e["t_s"]
    return None


def convergence(report, signal, reference):
    """Per order: (time to stay within SETTLE_DB above the final level, time to stay at the
    goal), both from switching compensation on to the END of the first window after which every
    later window qualifies. The final level is the series' last window (same length)."""
    ws = series(report)
    t_on = enable_time(report)
    out = []
    for k, o in enumerate(ORDERS):
        lev = [w["harmonics_db"][signal][o] for w in ws]
        final = max(lev[-1], SETTLE_FLOOR_DB)

        def settle(ok):
            j = len(lev)
            while j > 0 and ok(lev[j - 1]):
                j -= 1
            return ws[j]["to_s"] - t_on if j < len(lev) else None

        out.append((settle(lambda v: v <= final + SETTLE_DB),
                    settle(lambda v: v <= reference[k] - GOAL_DB), final))
    return out


# Robustness scenarios beyond the first ones: the other stiffness sign combinations, with noise,
# and the worst ratio without identification (the "before").
ROBUSTNESS_EXTRA = ["paper_a_compound_200hz_kx_minus20_ki_plus20",
                    "paper_a_compound_200hz_plant_minus20",
                    "paper_a_compound_200hz_kx_plus20_ki_minus20_noise",
                    "paper_a_compound_200hz_kx_minus20_ki_plus20_noise",
                    "paper_a_compound_200hz_kx_plus20_ki_minus20_design_values"]
ROBUSTNESS = ["paper_a_compound_200hz", "paper_a_compound_200hz_noise",
              "paper_a_compound_200hz_kx_plus20_ki_minus20_design_values",
              "paper_a_compound_200hz_plant_plus20", "paper_a_compound_200hz_kx_plus20",
              "paper_a_compound_200hz_kx_plus20_ki_minus20",
              "paper_a_compound_200hz_kx_minus20_ki_plus20",
              "paper_a_compound_200hz_plant_minus20",
              "paper_a_compound_200hz_kx_plus20_ki_minus20_noise",
              "paper_a_compound_200hz_kx_minus20_ki_plus20_noise"]


# The generalized notch filter in the same robustness cases (no identification: design values).
GNF_ROBUSTNESS = ["paper_a_gnf_200hz", "paper_a_gnf_200hz_noise", "paper_a_gnf_200hz_plant_plus20",
                  "paper_a_gnf_200hz_kx_plus20", "paper_a_gnf_200hz_kx_plus20_ki_minus20"]


def plant_stiffness(name):
    """The scenario's plant k_x, k_i (overrides, else paper A's Table 1 values)."""
    with open(os.path.join(REPO, "config", "scenarios", name + ".json")) as f:
        o = json.load(f)["plant"].get("overrides", {})
    return o.get("k_x", 2.8e6), o.get("k_i", 416.0)


def identified(report):
    """The x axis's identified (k_x, k_i, adopted), or None without an identification."""
    for e in report["events"]:
        if e["type"] == "stiffness_identified":
            a = e["axes"][0]
            return a["k_x_N_m"], a["k_i_N_A"], a["adopted"]
    return None


def fmt(v, digits=1):
    if isinstance(v, str):
        return v
    return "–" if v is None else ("%.*f" % (digits, v))


def floored(v):
    return "< %.0f" % SHOW_FLOOR_DB if (not isinstance(v, str) and v is not None
                                       and v < SHOW_FLOOR_DB) else v


def triple(values, digits=1):
    return " / ".join(fmt(floored(v), digits) for v in values)


def diff(a, b):
    """a - b per order; where b is below SHOW_FLOOR_DB, the bound "> a - floor"."""
    out = []
    for x, y in zip(a, b):
        if x is None or y is None:
            out.append(None)
        elif y < SHOW_FLOOR_DB:
            out.append("> %.0f" % (x - SHOW_FLOOR_DB))
        else:
            out.append(x - y)
    return tuple(out)


def sequence_table(hz, pid, rc, comp, paper_gains, lines, gnf=()):
    p = PAPER[hz]
    ref_i = levels(comp, "pid", "i_x")
    ref_f = levels(comp, "pid", "f_x")
    lines.append("| case | current 1x / 3x / 5x [dB re 1 A] | force 1x / 3x / 5x [dB re 1 N] |"
                 " force below PID only [dB] |")
    lines.append("|---|---|---|---|")
    rows = [("PID only (`paper_a_pid_%dhz.json`, noise on)" % hz, levels(pid, "steady", "i_x"),
             levels(pid, "steady", "f_x"), None),
            ("PID only (`paper_a_compound_%dhz.json` before switching on)" % hz, ref_i, ref_f,
             (0.0, 0.0, 0.0)),
            ("PID + RC (`paper_a_rc_%dhz.json`, last 0.5 s)" % hz, levels(rc, "final", "i_x"),
             levels(rc, "final", "f_x"), diff(levels(rc, "pid", "f_x"), levels(rc, "final", "f_x"))),
            ("compound (`paper_a_compound_%dhz.json`, last 0.5 s)" % hz,
             levels(comp, "final", "i_x"), levels(comp, "final", "f_x"),
             diff(ref_f, levels(comp, "final", "f_x")))]
    if paper_gains is not None:
        rows.append(("compound, paper's gains (`paper_a_compound_%dhz_paper_gains.json`, 3.5-4 s"
                     " after switching on)" % hz, levels(paper_gains, "final", "i_x"),
                     levels(paper_gains, "final", "f_x"),
                     diff(levels(paper_gains, "pid", "f_x"), levels(paper_gains, "final", "f_x"))))
    for label, rep_ in gnf:
        rows.append((label, levels(rep_, "final", "i_x"), levels(rep_, "final", "f_x"),
                     diff(levels(rep_, "pid", "f_x"), levels(rep_, "final", "f_x"))))
    for name, i, f, red in rows:
        lines.append("| %s | %s | %s | %s |" % (name, triple(i), triple(f),
                                               triple(red) if red else ""))
    lines.append("")
    lines.append("Paper A at %d Hz (its dB reference is not stated; its force reductions are the"
                 " comparable figures):" % hz)
    lines.append("")
    lines.append("| paper | current 1x / 3x / 5x | force 1x / 3x / 5x | force reduction [dB] |")
    lines.append("|---|---|---|---|")
    for src, label in (("sim", "simulation"), ("exp", "experiment")):
        cur = p.get("current", {}).get(src, {})
        frc = p.get("force", {}).get(src, {})
        if not cur and not frc:
            continue
        for case, cname in (("none", "no suppression"), ("rc", "repetitive control"),
                            ("proposed", "proposed")):
            c = cur.get(case)
            f = frc.get(case)
            red = diff(frc["none"], f) if (f and "none" in frc and case != "none") else None
            if c is None and f is None:
                continue
            lines.append("| %s, %s | %s | %s | %s |" % (label, cname, triple(c) if c else "",
                                                        triple(f) if f else "",
                                                        triple(red) if red else ""))
    lines.append("")


def convergence_table(rows, lines):
    lines.append("| scenario | signal | final level 1x / 3x / 5x [dB re 1 N] | below PID only [dB] |"
                 " within %g dB of final after [s] | %g dB goal held after [s] |"
                 % (SETTLE_DB, GOAL_DB))
    lines.append("|---|---|---|---|---|---|")
    for name, report, signal in rows:
        ref = levels(report, "pid", signal)
        conv = convergence(report, signal, ref)
        finals = tuple(c[2] for c in conv)
        lines.append("| `%s.json` | %s | %s | %s | %s | %s |" % (
            name, signal, triple(finals), triple(diff(ref, finals)),
            triple(tuple(c[0] for c in conv), 2), triple(tuple(c[1] for c in conv), 2)))
    lines.append("")


def fallback_note(report):
    """", fell back to PID at t = X s" if the controller dropped its compensation, else ""."""
    for e in report["events"]:
        if e["type"] == "fallback_to_pid":
            return ", fell back to PID at t = %.2f s" % e["t_s"]
    t = (report.get("supervised") or {}).get("fallback_t_s")
    return ", fell back to PID at t = %.2f s" % t if t is not None else ""


def ramp_reduction(ramp, pid, signals=("f_x",)):
    """Per order, the force below PID only in each window of the two ramps' "ramp_"/"conv_"
    series (same windows; the least over the signals), and the rotor speeds of the windows."""
    a = series(ramp, "ramp_") or series(ramp)
    b = series(pid, "ramp_") or series(pid)
    red = [[min(wb["harmonics_db"][sig][o] - wa["harmonics_db"][sig][o] for sig in signals)
            for wa, wb in zip(a, b)] for o in ORDERS]
    return red, [w["rotor_hz"] for w in a]


def ramp_table(r, lines):
    """The 50 -> 300 Hz ramp: compound with scheduled and with fixed theta, and the GNF."""
    lines.append("## Speed ramp 50 -> 300 Hz at 20 Hz/s")
    lines.append("")
    lines.append("Force harmonics below PID only in every 0.1 s window of the ramp (2 Hz of speed"
                 " each), window by window against the PID-only run of the same sequence. Sensor"
                 " noise off: in 0.1 s windows the noise alone reads about -10 dB re 1 N at 3x and"
                 " 5x, near the PID-only levels. Why 0.1 s: the levels are a Hann-windowed DFT at"
                 " the window's mean speed; in 0.5 s the 5x of a 20 Hz/s ramp sweeps 50 Hz (25"
                 " bins), and the PID-only reference reads up to 8 dB low. Goal: at least %.0f dB"
                 " in every window." % RAMP_GOAL_DB)
    lines.append("")
    lines.append("| method | scenario (PID-only reference) | windows | speed [Hz] | smallest"
                 " below PID 1x / 3x / 5x [dB] | at [Hz] | at the end [dB] | goal |")
    lines.append("|---|---|---|---|---|---|---|---|")
    rows = [("compound, scheduled theta, runout 1x/3x/5x calibrated",
             "paper_a_compound_ramp_scheduled", "paper_a_pid_ramp"),
            ("compound, scheduled theta, runout 1x calibrated (3x/5x left to the RC)",
             "paper_a_compound_ramp_scheduled_rc", "paper_a_pid_ramp"),
            ("compound, scheduled theta, runout 1x calibrated, RC with a low-frequency shelf"
             " (`compound_paper_a_rc_boost.json`)", "paper_a_compound_ramp_scheduled_rc_boost",
             "paper_a_pid_ramp"),
            ("compound, theta fixed at paper A's -170 deg", "paper_a_compound_ramp_fixed_theta",
             "paper_a_pid_ramp"),
            ("generalized notch", "paper_a_gnf_ramp_50_300hz", "paper_a_pid_ramp_50_300hz")]
    for label, name, ref in rows:
        red, hz = ramp_reduction(r[name], r[ref])
        worst = tuple(min(x) for x in red)
        at = "/".join("%.0f" % hz[x.index(min(x))] for x in red)
        ok = all(v >= RAMP_GOAL_DB for v in worst)
        lines.append("| %s%s | `%s.json` (`%s.json`) | %d | %.0f-%.0f | %s | %s | %s | %s |" % (
            label, fallback_note(r[name]), name, ref, len(hz), hz[0], hz[-1], triple(worst), at,
            triple(tuple(x[-1] for x in red)), "met" if ok else "not met"))
    lines.append("")
    lines.append("The ramp controller (`compound_paper_a_runout_135.json`) subtracts the calibrated"
                 " 1x, 3x and 5x runout; the fixed-speed scenarios above use `compound_paper_a.json`,"
                 " 1x only, so that 3x and 5x are the RC's. With only 1x calibrated (the second row)"
                 " the scheduled ramp misses the goal at 3x and 5x near 55 Hz: the RC's target there, the PID's response"
                 " to the runout, moves with speed, and at low speed the RC follows slowly (1/e"
                 " 0.24 s at 3x of 55 Hz against 0.022 s at 200 Hz, `compound_design_test.cpp`)."
                 " In model A the runout is the only source of 3x and 5x, and the noise-free slow roll"
                 " measures it to 0.005 deg, so the table removes them almost exactly; on a rig the"
                 " RC follows what the calibration misses (and any other 3x or 5x), slowly at low"
                 " speed. Fixed theta: the notch diverges within 0.1 s of switching on and the"
                 " supervisor falls back to PID.")
    lines.append("")
    boost = r["paper_a_compound_rc_boost_200hz"]
    lines.append("The low-frequency shelf (third row, `repetitive.low_boost` 2.25 below 1000 rad/s,"
                 " `docs/controller.md`) gives the RC more gain at the low harmonics of low speed;"
                 " the small-gain bound then allows K_rc 0.0071 instead of 0.0101 A/A (the shelf's"
                 " phase lag near 1 kHz), and its 1x tooth forgets at 0.95. A causal stage cannot"
                 " buy much: the 1/e time of 3x at 55 Hz falls from 0.24 to 0.20 s, yet the RC"
                 " follows the ramp's moving target from the second window on. The price is paid at"
                 " fixed speed: at 200 Hz (`paper_a_compound_rc_boost_200hz.json`) the force is %s dB"
                 " below PID only at 1x / 3x / 5x, against %s dB with `compound_paper_a.json`, and"
                 " 3x and 5x learn 2-3 times more slowly there." % (
                     triple(diff(levels(boost, "pid", "f_x"), levels(boost, "final", "f_x"))),
                     triple(diff(levels(r["paper_a_compound_200hz"], "pid", "f_x"),
                                 levels(r["paper_a_compound_200hz"], "final", "f_x")))))
    lines.append("")


def gnf_comparison(r, lines):
    """Herzog's generalized notch filter beside the compound controller, scenario by scenario."""
    lines.append("| scenario pair | signal | method | current below PID only 1x / 3x / 5x [dB] |"
                 " force below PID only 1x / 3x / 5x [dB] | %g dB force goal held after [s] |"
                 % GOAL_DB)
    lines.append("|---|---|---|---|---|---|")
    pairs = [("200 Hz", "i_x", "f_x", "paper_a_compound_200hz", "paper_a_gnf_200hz"),
             ("250 Hz", "i_x", "f_x", "paper_a_compound_250hz", "paper_a_gnf_250hz"),
             ("model C 200 Hz, axis xA", "i_xA", "f_xA", "model_c_compound_200hz",
              "model_c_gnf_200hz"),
             ("model C 200 Hz, axis yB", "i_yB", "f_yB", "model_c_compound_200hz",
              "model_c_gnf_200hz"),
             ("200 Hz, sensor noise (1 s windows)", "i_x", "f_x", "paper_a_compound_200hz_noise",
              "paper_a_gnf_200hz_noise"),
             ("200 Hz, k_x +20 %", "i_x", "f_x", "paper_a_compound_200hz_kx_plus20",
              "paper_a_gnf_200hz_kx_plus20"),
             ("200 Hz, current-free GNF", "i_x", "f_x", None, "paper_a_gnf_current_200hz")]
    for title, isig, fsig, ours, theirs in pairs:
        for method, name in (("compound (ours)", ours), ("generalized notch", theirs)):
            if name is None:
                continue
            rep_ = r[name]
            ci = diff(levels(rep_, "pid", isig), levels(rep_, "final", isig))
            cf = diff(levels(rep_, "pid", fsig), levels(rep_, "final", fsig))
            held = ("(noise-limited windows)" if name.endswith("noise") else
                    triple(tuple(c[1] for c in convergence(rep_, fsig, levels(rep_, "pid", fsig))),
                           2))
            lines.append("| %s | %s | %s (`%s.json`%s) | %s | %s | %s |" % (
                title, fsig, method, name, fallback_note(rep_), triple(ci), triple(cf), held))
    lines.append("")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    results_common.add_arguments(ap, os.path.join(REPO, "docs", "results", "paper_a.md"))
    args = ap.parse_args()
    ambd = results_common.find_ambd(args.ambd, TOOL)

    names = ["paper_a_pid_200hz", "paper_a_pid_250hz", "paper_a_rc_200hz", "paper_a_rc_250hz",
             "paper_a_compound_200hz", "paper_a_compound_250hz",
             "paper_a_compound_200hz_paper_gains", "paper_a_compound_200hz_noise",
             "paper_a_compound_200hz_plant_plus20", "paper_a_compound_200hz_kx_plus20",
             "paper_a_compound_200hz_kx_plus20_ki_minus20", "model_c_pid_200hz",
             "model_c_compound_200hz", "paper_a_gnf_200hz", "paper_a_gnf_250hz",
             "paper_a_gnf_current_200hz", "paper_a_gnf_200hz_noise",
             "paper_a_gnf_200hz_plant_plus20", "paper_a_gnf_200hz_kx_plus20",
             "paper_a_gnf_200hz_kx_plus20_ki_minus20", "model_c_gnf_200hz",
             "paper_a_gnf_ramp_50_300hz", "paper_a_pid_ramp_50_300hz",
             "paper_a_compound_ramp_scheduled", "paper_a_compound_ramp_scheduled_rc",
             "paper_a_compound_ramp_fixed_theta",
             "paper_a_pid_ramp", "model_c_compound_ramp", "model_c_pid_ramp",
             "paper_a_compound_ramp_scheduled_rc_boost", "paper_a_compound_rc_boost_200hz"] + ROBUSTNESS_EXTRA
    with tempfile.TemporaryDirectory() as tmp:
        r = {n: results_common.simulate(ambd, os.path.join(results_common.SCENARIOS, n + ".json"),
                                        os.path.join(tmp, n + ".json"), TOOL) for n in names}
    version = results_common.stamp(r.values(), TOOL)

    L = []
    L.append("# Paper A: harmonic vibration suppression, reproduced")
    L.append("")
    L.append("Generated by `tools/paper_a_table.py` from `ambd simulate` reports (%s); do not"
             " edit by hand. Scenarios: `config/scenarios/`, controllers: `config/controllers/`"
             " (their `derivation` sections give every gain's reason), design notes:"
             " `docs/controller.md` (compound controller)." % version)
    L.append("")
    L.append("Model A (`config/plants/paper_a.json`): the model check's reading of paper A,"
             " unbalance 1.33 um, runout 0.20 / 0.157 / 0.090 um at 1x / 3x / 5x. Levels are"
             " Hann-windowed FFT amplitudes in dB re 1 A and 1 N (`docs/scenario.md`); the"
             " paper's force axis has another, unstated reference, so its reductions are the"
             " comparable figures. Each compound scenario calibrates the 1x runout at a 2 Hz"
             " slow roll, spins up under PID and switches compensation on from the PID steady"
             " state at t = 6 s; the PID + RC scenarios switch on at t = 1 s.")
    L.append("")
    for hz in (200, 250):
        L.append("## %d Hz: PID only, PID + repetitive control, compound" % hz)
        L.append("")
        gnf = [("generalized notch filter, Herzog 1996 (`paper_a_gnf_%dhz.json`, last 0.5 s)"
                % hz, r["paper_a_gnf_%dhz" % hz])]
        if "paper_a_gnf_current_%dhz" % hz in r:
            gnf.append(("generalized notch filter, current-free form"
                        " (`paper_a_gnf_current_%dhz.json`, last 0.5 s)" % hz,
                        r["paper_a_gnf_current_%dhz" % hz]))
        sequence_table(hz, r["paper_a_pid_%dhz" % hz], r["paper_a_rc_%dhz" % hz],
                       r["paper_a_compound_%dhz" % hz],
                       r.get("paper_a_compound_%dhz_paper_gains" % hz), L, gnf)
    L.append("## Convergence after switching compensation on")
    L.append("")
    L.append("Levels in back-to-back windows of 0.05 s (0.1 s with noise) from the switch-on;"
             " a time is the end of the first window after which every later window qualifies"
             " (so it is late by up to one window). \"Final\" is the series' last window. Goal:"
             " every force harmonic %g dB below PID only and within %g dB of its final level"
             " %g s after switching on." % (GOAL_DB, SETTLE_DB, DEADLINE_S))
    L.append("")
    convergence_table([("paper_a_rc_200hz", r["paper_a_rc_200hz"], "f_x"),
                       ("paper_a_rc_250hz", r["paper_a_rc_250hz"], "f_x"),
                       ("paper_a_compound_200hz", r["paper_a_compound_200hz"], "f_x"),
                       ("paper_a_compound_250hz", r["paper_a_compound_250hz"], "f_x"),
                       ("paper_a_compound_200hz_paper_gains",
                        r["paper_a_compound_200hz_paper_gains"], "f_x"),
                       ("paper_a_gnf_200hz", r["paper_a_gnf_200hz"], "f_x"),
                       ("paper_a_gnf_250hz", r["paper_a_gnf_250hz"], "f_x")], L)
    L.append("## Robustness (200 Hz)")
    L.append("")
    L.append("Sensor noise on (0.05 um, 2 mA rms, white): the harmonic levels of short windows are"
             " set by the noise (about -10 dB re 1 N at 3x and 5x in 0.1 s windows under PID),"
             " so the final levels are read over the last 1 s, and the PID-only reference over"
             " the 1 s before switching on. Plant stiffnesses off: the plant is overridden; the"
             " controller starts from its design values (`design_plant`) and, where the row"
             " says so, identifies the plant's before switching on.")
    L.append("")
    L.append("| scenario | plant k_x / k_i vs design | identified k_x / k_i (x axis) error |"
             " PID only force 1x / 3x / 5x | compound force 1x / 3x / 5x |"
             " below PID only [dB] | within %g dB of final after [s] |" % SETTLE_DB)
    L.append("|---|---|---|---|---|---|---|")
    for name in ROBUSTNESS + GNF_ROBUSTNESS:
        rep = r[name]
        ref = levels(rep, "pid", "f_x")
        fin = levels(rep, "final", "f_x")
        kx, ki = plant_stiffness(name)
        ident = identified(rep)
        id_txt = "none (design values)" if ident is None else "%+.2f %% / %+.2f %%%s" % (
            100.0 * (ident[0] / kx - 1.0), 100.0 * (ident[1] / ki - 1.0),
            "" if ident[2] else ", not adopted")
        conv = "(noise-limited windows)" if "noise" in name else triple(
            tuple(c[0] for c in convergence(rep, "f_x", ref)), 2)
        L.append("| `%s.json` | %+.0f %% / %+.0f %% | %s | %s | %s | %s | %s |" % (
            name, 100.0 * (kx / 2.8e6 - 1.0), 100.0 * (ki / 416.0 - 1.0), id_txt, triple(ref),
            triple(fin), triple(diff(ref, fin)), conv))
    L.append("")
    L.append("With the design values the stiffness compensation leaves (1 - 1/rho) of the"
             " displacement-stiffness force, rho = (k_x/k_i)_plant / (k_x/k_i)_design: for k_x"
             " +20 % and k_i -20 % (rho = 1.5, the `_design_values` row) a third of k_x x(1x),"
             " about 31 dB below PID only; the synchronous force is not measured, so no loop can"
             " correct the ratio. Every other off-design row identifies k_x and k_i on line first"
             " (`identify_stiffness` at 200 Hz under PID, 5.0-5.45 s: 50 mA test currents at"
             " 23.3 and 83.3 Hz, `docs/controller.md`) and adopts them; the PID-only reference is"
             " read after it. Noise rows: 0.05 um and 2 mA rms sensor noise, 1 s windows.")
    L.append("")
    L.append("## Model C (4-DOF rotor, two bearing planes), 200 Hz")
    L.append("")
    mp = r["model_c_pid_200hz"]
    for method, mc in (("compound (`model_c_compound_200hz.json`)", r["model_c_compound_200hz"]),
                       ("generalized notch (`model_c_gnf_200hz.json`)", r["model_c_gnf_200hz"])):
        L.append("| axis | PID only force (`model_c_pid_200hz.json`) | PID only force (before"
                 " switching on) | %s force, last 0.5 s%s | below PID only [dB] | within %g dB"
                 " of final after [s] |" % (method, fallback_note(mc), SETTLE_DB))
        L.append("|---|---|---|---|---|---|")
        for ax in ("xA", "yA", "xB", "yB"):
            sig = "f_" + ax
            ref = levels(mc, "pid", sig)
            fin = levels(mc, "final", sig)
            conv = convergence(mc, sig, ref)
            L.append("| %s | %s | %s | %s | %s | %s |" % (
                ax, triple(levels(mp, "spinning_200hz", sig)), triple(ref), triple(fin),
                triple(diff(ref, fin)), triple(tuple(c[0] for c in conv), 2)))
        L.append("")
    L.append("The notches run on the rotor's modes (`\"coordinates\": \"modal\"`, translational"
             " theta -100 deg, conical theta 30 deg, `docs/controller.md`); the RC's 1x tooth"
             " forgets at 0.9 per revolution (0.99 took 0.8 s to settle at 1x).")
    L.append("")
    red, hz = ramp_reduction(r["model_c_compound_ramp"], r["model_c_pid_ramp"],
                             ("f_xA", "f_yA", "f_xB", "f_yB"))
    worst = tuple(min(x) for x in red)
    first_met = []
    for x in red:
        ok = [i for i in range(len(x)) if all(v >= RAMP_GOAL_DB for v in x[i:])]
        first_met.append("%.0f" % hz[ok[0]] if ok else "-")
    L.append("Speed ramp 50 -> 230 Hz at 20 Hz/s (`model_c_compound_ramp.json` against the PID-only"
             " `model_c_pid_ramp.json`, 0.1 um couple unbalance at 40 deg so that the conical loop"
             " carries a disturbance, 1x runout calibrated, both notch phases scheduled from"
             " `theta_schedule_model_c_compound.json`%s), %d windows of 0.1 s, %.0f to %.0f Hz:"
             " force below PID only, least over the four axes and the ramp, 1x / 3x / 5x %s dB"
             " (at %s Hz); at least %.0f dB from %s Hz on; at the end %s dB. 3x and 5x are the"
             " RC's, slow at low speed as on model A (next section). The ramp ends at 230 Hz: the"
             " schedule ends at 240 Hz, where no conical phase is stable with this RC gain, and"
             " from about 255 Hz the conical whirl is unstable under the PID alone"
             " (`docs/stability.md`)." % (
                 fallback_note(r["model_c_compound_ramp"]), len(hz), hz[0], hz[-1], triple(worst),
                 "/".join("%.0f" % hz[x.index(min(x))] for x in red), RAMP_GOAL_DB,
                 " / ".join(first_met), triple(tuple(x[-1] for x in red))))
    L.append("")
    L.append("## Comparison: Herzog's generalized notch filter (1996)")
    L.append("")
    L.append("The comparison method (`docs/controller.md`, kind `generalized_notch`): the same PID"
             " with a generalized notch filter added at its output for 1x, 3x and 5x on every"
             " axis, c_h' = -eps T_h e e^{-j h phi}, with T_h the inverse of the sampled loop's"
             " response from the injection to the error at h Omega (a 2 x 2 or, for model C, a"
             " coupled 4 x 4 matrix), tabulated over speed. 1x minimises the force k_i i + k_x x"
             " with the same calibrated 1x runout as the compound controller, 3x and 5x the"
             " current (their only excitation is uncalibrated sensor runout, so current-free is"
             " force-free there); eps = 60 rad/s on every order. Same scenarios, same switch-on"
             " at t = 6 s. Below-PID figures are from each scenario's own PID window;"
             " \"> x\" means the final level is below %.0f dB (an exact cancellation in the"
             " noise-free linear model)." % SHOW_FLOOR_DB)
    L.append("")
    gnf_comparison(r, L)
    g, p = series(r["paper_a_gnf_ramp_50_300hz"]), series(r["paper_a_pid_ramp_50_300hz"])
    red = [[wp["harmonics_db"]["f_x"][o] - wg["harmonics_db"]["f_x"][o] for wg, wp in zip(g, p)]
           for o in ORDERS]
    L.append("Speed ramp 50 -> 300 Hz at 20 Hz/s with the generalized notch filter"
             " (`paper_a_gnf_ramp_50_300hz.json` against the PID-only"
             " `paper_a_pid_ramp_50_300hz.json`, %d windows of 0.1 s, %.0f to %.0f Hz%s):"
             " force below PID only, smallest over the ramp %s dB, at its end %s dB. During a"
             " ramp the pure integrator lags its moving target by about |dc/dt| / (eps |c|)."
             % (len(g), g[0]["rotor_hz"], g[-1]["rotor_hz"],
                fallback_note(r["paper_a_gnf_ramp_50_300hz"]), triple(tuple(min(x) for x in red)),
                triple(tuple(x[-1] for x in red))))
    L.append("")
    ramp_table(r, L)
    cal = [e for e in r["paper_a_compound_200hz"]["events"] if e["type"] == "runout_calibrated"]
    if cal:
        t = cal[0]["table"]
        L.append("## Runout calibration (slow roll at 2 Hz, `paper_a_compound_200hz.json`)")
        L.append("")
        L.append("| axis | order | measured runout | plant |")
        L.append("|---|---|---|---|")
        with open(os.path.join(REPO, "config", "plants", "paper_a.json")) as f:
            plant_runout = json.load(f)["params"]["runout"]["value"]
        # y lags x by 90 deg in each harmonic's own phase (docs/plant.md).
        truth = {(ax, h["order"]): "%.3f um at %.0f deg" % (
            h["amplitude_m"] * 1e6, h["phase_deg"] - (90 if ax == "y" else 0))
            for h in plant_runout for ax in ("x", "y")}
        for ax, lst in zip(t["axes"], t["per_axis"]):
            for h in lst:
                L.append("| %s | %dx | %.4f um at %.2f deg | %s |" % (
                    ax, h["order"], h["amplitude_m"] * 1e6, h["phase_deg"],
                    truth.get((ax, h["order"]), "")))
        L.append("")
    return results_common.write_or_check(args.out, "\n".join(L), args.check, TOOL)


if __name__ == "__main__":
    sys.exit(main())
