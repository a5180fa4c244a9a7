#!/usr/bin/env python3
"""Paper B's results table: PID against the decoupling controller, through `ambd simulate`.

Runs paper B's scenarios (config/scenarios/paper_b_pid_*.json: 20 um and 40 um x steps, an
18 um x sine) under three controllers -- paper B's PID, the alpha-order inverse + LQR, and the
same with the disturbance observer -- on the nominal plant and on the plant made deliberately
wrong (+-10 % on the PM coercivity H_c, the air gap X0, the coil inductance L and the passive
stiffness k_pr, all 16 sign combinations; the controllers stay nominal), and writes
docs/results/paper_b.md.

usage: tools/paper_b_table.py [--ambd build/ci/ambd] [--out docs/results/paper_b.md]
                              [--combinations 16]
Python 3 standard library only.
"""
import argparse
import itertools
import json
import os
import random
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CONTROLLERS = [
    ("PID", "config/controllers/pid_paper_b.json"),
    ("inverse + LQR", "config/controllers/decoupled_lqr_paper_b.json"),
    ("inverse + LQR + DOB", "config/controllers/decoupled_lqr_dob_paper_b.json"),
]
CASES = [
    # name, scenario, paper: simulation PID, simulation decoupled, experiment PID, experiment dec.
    ("20 um x step", "config/scenarios/paper_b_pid_step_20um.json", 7.6, 0.0, None, None),
    ("40 um x step", "config/scenarios/paper_b_pid_step_40um.json", None, None, 21.3, 2.9),
    ("18 um x sine (5 Hz)", "config/scenarios/paper_b_pid_sine_18um.json", 4.9, 0.0, 8.4, 1.5),
]
PERTURBED_KEYS = ("H_c", "X0", "L", "k_pr")
GOAL = 0.05  # decoupled y cross-talk / PID's on the same plant


def nominal_params():
    with open(os.path.join(REPO, "config/plants/paper_b.json")) as f:
        return {k: v["value"] for k, v in json.load(f)["params"].items() if k != "runout"}


def nominal_kx(p):
    """k_x(0, 0) of eq (4) = (F G)^2 / (4 mu0 A X0): the scale of the k_pr perturbation."""
    f = p["H_c"] * p["h_pm"]
    g = p["mu0"] * p["mu_r"] * p["A_pm"] / p["h_pm"]
    return (f * g) ** 2 / (4 * p["mu0"] * p["A"] * p["X0"])


def perturbation(signs):
    """Overrides for one sign combination (s_Hc, s_X0, s_L, s_kpr), each +-1. The nominal k_pr is
    0, so its +-10 % is taken of the bearing's negative stiffness k_x(0, 0) = 2.565e6 N/m."""
    p = nominal_params()
    o = {k: p[k] * (1 + 0.1 * s) for k, s in zip(PERTURBED_KEYS[:3], signs[:3])}
    o["k_pr"] = p["k_pr"] + 0.1 * signs[3] * nominal_kx(p)
    return o


class Runner:
    def __init__(self, ambd, workdir):
        self.ambd = ambd
        self.workdir = workdir
        self.count = 0

    def run(self, scenario, controller, overrides=None, noise=True, commands=True):
        with open(os.path.join(REPO, scenario)) as f:
            s = json.load(f)
        # The copy lives in workdir: the files it names must be absolute (a relative path in a
        # scenario resolves against the scenario's own folder).
        folder = os.path.dirname(os.path.join(REPO, scenario))
        s["plant"]["params"] = os.path.join(folder, s["plant"]["params"])
        s["controller"] = os.path.join(REPO, controller)
        if overrides:
            s["plant"]["overrides"] = overrides
        if not noise:
            s["disturbances"] = {"noise": {"rms_m": 0.0, "current_rms_A": 0.0}}
        if not commands:
            s["commands"] = [c for c in s["commands"] if c["command"] == "levitate"]
        self.count += 1
        path = os.path.join(self.workdir, "s%d.json" % self.count)
        out = os.path.join(self.workdir, "r%d.json" % self.count)
        with open(path, "w") as f:
            json.dump(s, f)
        r = subprocess.run([self.ambd, "simulate", path, "--quiet", "--out", out],
                           capture_output=True, text=True)
        if r.returncode == 2 or not os.path.exists(out):
            sys.exit("ambd simulate failed on %s:\n%s%s" % (scenario, r.stdout, r.stderr))
        with open(out) as f:
            return json.load(f)


def windows(report):
    """(the window before the x command, the window after it)."""
    w = report["windows"]
    before = [v for k, v in w.items() if k.startswith("before")]
    after = [v for k, v in w.items() if not k.startswith("before")]
    return before[0], after[0]


def y_excursion_um(report):
    """Largest |y_true - mean y_true before the x command| after it [um]."""
    before, after = windows(report)
    base = before["mean"]["y_true"]
    return 1e6 * max(after["max"]["y_true"] - base, base - after["min"]["y_true"])


def fmt(v, digits=2):
    return "-" if v is None else ("%.*f" % (digits, v))


def pct(a, b):
    return "%.1f %%" % (100.0 * a / b) if b else "-"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    default_ambd = os.path.join(REPO, "build/release/ambd")
    if not os.path.exists(default_ambd):
        default_ambd = os.path.join(REPO, "build/ci/ambd")
    ap.add_argument("--ambd", default=default_ambd)
    ap.add_argument("--out", default=os.path.join(REPO, "docs/results/paper_b.md"))
    ap.add_argument("--combinations", type=int, default=16,
                    help="sign combinations of the perturbation (16: all; fewer: a seeded sample)")
    args = ap.parse_args()
    combos = list(itertools.product((-1, 1), repeat=4))
    if args.combinations < len(combos):
        combos = sorted(random.Random(1).sample(combos, args.combinations))

    lines = []
    emit = lines.append
    with tempfile.TemporaryDirectory() as tmp:
        r = Runner(args.ambd, tmp)
        emit("# Paper B: decoupling control of the 2-DOF hybrid bearing, reproduced")
        emit("")
        emit("Generated by `tools/paper_b_table.py` (it runs `ambd simulate`; do not edit by "
             "hand). Plant: model B, `config/plants/paper_b.json` (20 kg, gravity on y, sensor "
             "noise 0.05 um rms, current noise 2 mA rms, 10 kHz, one sample of computation "
             "delay). Controllers: " + "; ".join("%s `%s`" % c for c in CONTROLLERS) + ".")
        emit("")
        emit("**y excursion**: the largest |y_true - (mean of y_true before the x command)| "
             "after it, in um (y_true: the rotor, not the sensor). The paper's figures are "
             "peak values read off its plots.")
        emit("")

        # 1. Paper B's cases on the nominal plant.
        emit("## 1. Paper B's cases, nominal plant")
        emit("")
        emit("| case | paper sim. PID | paper sim. decoupled | paper exp. PID | paper exp. "
             "decoupled | " + " | ".join(c[0] for c in CONTROLLERS) +
             " | decoupled / PID (paper exp.) | inverse + LQR / PID |")
        emit("|---|---|---|---|---|" + "---|" * len(CONTROLLERS) + "---|---|")
        nominal = {}
        for name, scn, ps, psd, pe, ped in CASES:
            ex = [y_excursion_um(r.run(scn, c)) for _, c in CONTROLLERS]
            nominal[name] = ex
            emit("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
                name, fmt(ps, 1), fmt(psd, 1), fmt(pe, 1), fmt(ped, 1),
                " | ".join(fmt(v) for v in ex), pct(ped, pe) if pe else "-", pct(ex[1], ex[0])))
        emit("")
        emit("What the decoupled figures are made of: the same runs without sensor and current "
             "noise (the coupling alone), and with noise but without the x command (the noise "
             "floor of the y excursion over the same window):")
        emit("")
        emit("| case | " + " | ".join("%s, noise-free" % c[0] for c in CONTROLLERS) +
             " | " + " | ".join("%s, no x command" % c[0] for c in CONTROLLERS) + " |")
        emit("|---|" + "---|" * (2 * len(CONTROLLERS)))
        floors = []
        for name, scn, *_ in CASES:
            quiet = [y_excursion_um(r.run(scn, c, noise=False)) for _, c in CONTROLLERS]
            floor = [y_excursion_um(r.run(scn, c, commands=False)) for _, c in CONTROLLERS]
            floors += floor[1:]
            emit("| %s | %s | %s |" % (name, " | ".join(fmt(v, 3) for v in quiet),
                                       " | ".join(fmt(v, 3) for v in floor)))
        emit("")

        # 2. The model deliberately wrong.
        emit("## 2. The model deliberately wrong")
        emit("")
        emit("The plant with +-10 %% on the PM coercivity H_c (the magnetomotive force F = H_c "
             "h_pm), the air gap X0, the coil inductance L (so T_AMP) and the passive stiffness "
             "k_pr, %s; the controllers keep the nominal model. The nominal k_pr is 0, so its "
             "+-10 %% is taken of the negative stiffness k_x(0, 0) = %.4g N/m. Goal: decoupled "
             "y cross-talk <= %d %% of the PID's on the same plant (paper's experiment: 13.6 %% "
             "and 17.9 %%)." % (
                 "all %d sign combinations" % len(combos) if len(combos) == 16 else
                 "a seeded sample of %d sign combinations" % len(combos),
                 nominal_kx(nominal_params()), round(100 * GOAL)))
        emit("")
        emit("The decoupled excursions with noise are mostly the noise floor of section 1 "
             "(%.2f-%.2f um); the noise-free columns are the coupling the model error "
             "leaves. Where the PID's x reaches the touchdown ring (touchdowns > 0) its y "
             "excursion includes the contact." % (min(floors), max(floors)))
        emit("")
        worst = {}
        for name, scn, *_ in CASES[1:]:
            emit("### %s" % name)
            emit("")
            emit("| H_c | X0 | L | k_pr | " + " | ".join("%s [um]" % c[0] for c in CONTROLLERS) +
                 " | " + " | ".join("%s / PID" % c[0] for c in CONTROLLERS[1:]) +
                 " | " + " | ".join("%s, noise-free [um]" % c[0] for c in CONTROLLERS[1:]) +
                 " | touchdowns (PID) |")
            emit("|---|---|---|---|" + "---|" * (3 * len(CONTROLLERS) - 1))
            ratios = [[] for _ in CONTROLLERS[1:]]
            for signs in combos:
                o = perturbation(signs)
                reps = [r.run(scn, c, overrides=o) for _, c in CONTROLLERS]
                ex = [y_excursion_um(rep) for rep in reps]
                quiet = [y_excursion_um(r.run(scn, c, overrides=o, noise=False))
                         for _, c in CONTROLLERS[1:]]
                for i in range(len(CONTROLLERS) - 1):
                    ratios[i].append(ex[i + 1] / ex[0])
                sign = lambda s: "+10 %" if s > 0 else "-10 %"
                emit("| %s | %s | %s | %s | %s | %s | %s | %d |" % (
                    *(sign(s) for s in signs), " | ".join(fmt(v) for v in ex),
                    " | ".join(pct(ex[i + 1], ex[0]) for i in range(len(CONTROLLERS) - 1)),
                    " | ".join(fmt(v, 3) for v in quiet), reps[0]["touchdowns"]))
            worst[name] = [max(x) for x in ratios]
            emit("")
            emit("Worst case: " + ", ".join(
                "%s %.1f %% of PID's (%s)" % (CONTROLLERS[i + 1][0], 100 * w,
                                             "meets the goal" if w <= GOAL else "MISSES the goal")
                for i, w in enumerate(worst[name])) + ".")
            emit("")

        # 3. The x step response itself.
        emit("## 3. Step response of x")
        emit("")
        emit("x_true after the step (window 0.2-0.6 s). Overshoot: peak beyond the commanded "
             "step, as a fraction of it; steady-state error: (settled - commanded) / commanded; "
             "rise 10-90 % and settling into +-2 % of the settled change, both from the step. "
             "The paper's PID has almost no integral action (Ti = 143 s) and T(0) ~ 3, so it "
             "settles far beyond the command; its overshoot about its own settled value is in "
             "brackets. After the 40 um step its x settles against the touchdown ring "
             "(clearance 100 um). Perturbed: H_c +10 %, X0 -10 %, L +10 %, k_pr +10 % (the "
             "case with the largest static error of the inverse alone).")
        emit("")
        emit("| case | plant | controller | peak [um] | overshoot | settled [um] | "
             "steady-state error | rise [ms] | settling [ms] | touchdowns |")
        emit("|---|---|---|---|---|---|---|---|---|---|")
        for name, scn, *_ in CASES[:2]:
            for plant, o in (("nominal", None), ("perturbed", perturbation((1, -1, 1, 1)))):
                for cname, c in CONTROLLERS:
                    rep = r.run(scn, c, overrides=o)
                    sr = windows(rep)[1]["step_response"]
                    target = sr["target"]
                    over = (sr["peak"] - target) / (target - sr["initial"])
                    own = " (%.1f %%)" % (100 * sr["overshoot"]) if abs(
                        sr["steady_state_error"]) > 0.05 else ""
                    settle = sr["settling_time_s"]
                    error = sr["steady_state_error"] if abs(sr["steady_state_error"]) >= 5e-4 else 0.0
                    emit("| %s | %s | %s | %.1f | %.1f %%%s | %.1f | %+.1f %% | %.1f | %s | %d |" % (
                        name, plant, cname, 1e6 * sr["peak"], 100 * max(0.0, over), own,
                        1e6 * sr["final"], 100 * error,
                        1e3 * sr["rise_time_s"], fmt(None if settle is None else 1e3 * settle, 1),
                        rep["touchdowns"]))
        emit("")

        # 4. What the stiffness costs: noise.
        emit("## 4. Noise at rest")
        emit("")
        emit("The nominal plant levitated without commands (window 0.1-0.2 s of the 20 um step "
             "scenario): rms about the mean of the current reference, the coil current and the "
             "rotor's y. The paper's Q asks for a 5475 rad/s pole, so the decoupled loops pass "
             "more sensor noise into the coils than the PID (86.8 Hz crossover).")
        emit("")
        emit("| controller | i_ref_x [mA rms] | i_x [mA rms] | y_true [um rms] |")
        emit("|---|---|---|---|")
        for cname, c in CONTROLLERS:
            w = windows(r.run(CASES[0][1], c, commands=False))[0]
            ac = lambda sig: (max(0.0, w["rms"][sig] ** 2 - w["mean"][sig] ** 2)) ** 0.5
            emit("| %s | %.1f | %.1f | %.3f |" % (cname, 1e3 * ac("i_ref_x"), 1e3 * ac("i_x"),
                                                   1e6 * ac("y_true")))
        emit("")
        emit("(%d runs of `ambd simulate`.)" % r.count)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote %s" % args.out)
    for name, w in worst.items():
        print("%s: worst decoupled/PID %s" % (name, ", ".join("%.1f %%" % (100 * x) for x in w)))
    return 0 if all(x <= GOAL for w in worst.values() for x in w) else 1


if __name__ == "__main__":
    sys.exit(main())
