#!/usr/bin/env python3
"""The proof of issue 6 item 6: `vtm diagnose` finds an effect the model lacks.

usage: prove.py VTM WORKDIR CASE...      (CASE: a name below, or `two_mass`, `loop`, `all`)

Each case takes a nominal model of this folder (two_mass.yaml, loop.yaml), writes a truth
model that includes it and adds one effect the nominal model lacks (or none), runs the truth
with `vtm run`, adds seeded noise (white, or AR(1) correlated) to the traces and writes them
as the "measured" data of an experiment. Then `vtm diagnose NOMINAL EXPERIMENT --format json
--apply OUT.yaml` must, for an effect case:
  - accept the true kind on the true target first (heat_loss: to the true ambient;
    heat_gain: with the true signal),
  - with its parameter within 20 % of the truth,
  - rmse after < 1.2 x the noise, rmse before > 5 x the noise,
and `vtm compare OUT.yaml EXPERIMENT` must show that rmse after (within 1e-4 relative), and
`vtm calibrate OUT.yaml EXPERIMENT --param` of the effect's parameter must stay at diagnose's
value (within 2 of its standard errors).
For a noise case (white, AR(1), white on a slow drift) nothing may be accepted. The truth
effects are written without the components diagnose uses where they can be (a table in place of a gain, shifted thresholds
in place of a shifted sensor), so a case does not prove an effect by its own construction.
Prints one line per check and exits 1 when one failed. Python standard library only.
"""
import csv, json, math, os, random, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))

# name: nominal, truth (components and extras added to the nominal), traces to measure,
# sampling interval, noise (sigma [K], rho of AR(1), optional drift: amplitude [K] and period
# [s] of a slow sinusoid added), expected (kind, target, via, param, value)
CASES = {
    "input_lag": dict(
        model="two_mass", measure=["block.T"], dt=5, sigma=0.05, rho=0, seed=11,
        truth="""components:
  heater_true_lag: {type: lag, input: load.Q, tau: "150 s"}
  heater: {Q: heater_true_lag.y}
""", want=("input_lag", "heater.Q", None, "tau", 150.0)),
    "sensor_lag": dict(   # slopes from IDAS sensitivities (--gradient sens)
        model="two_mass", measure=["block.T"], dt=5, sigma=0.05, rho=0, seed=12,
        args=["--gradient", "sens"],
        reads={"block.T": "probe.y"},
        truth="""components:
  probe: {type: lag, input: block.T, tau: "90 s"}
""", want=("sensor_lag", "block.T", None, "tau", 90.0)),
    "heat_loss": dict(
        model="two_mass", measure=["block.T"], dt=5, sigma=0.05, rho=0, seed=13,
        truth="""components:
  leak: {type: conductor, a: block, b: ambient, G: "6 W/K"}
""", want=("heat_loss", "block", "ambient", "G", 6.0)),
    "heat_gain": dict(   # slopes from IDAS sensitivities (--gradient sens)
        model="two_mass", measure=["block.T", "shell.T"], dt=5, sigma=0.05, rho=0, seed=14,
        args=["--gradient", "sens"],
        truth="""tables:
  stray_fraction:   # 12 % of the heater's power reaches the shell directly
    x: {unit: W, values: [0, 2000]}
    y: {unit: W, values: [0, 240]}
components:
  stray: {type: heat_source, node: shell, Q: {lookup: stray_fraction, x: load.Q}}
""", want=("heat_gain", "shell", "load.Q", "k", 0.12)),
    "noise_white": dict(
        model="two_mass", measure=["block.T"], dt=5, sigma=0.05, rho=0, seed=15,
        truth="", want=None),
    "noise_correlated": dict(
        model="two_mass", measure=["block.T"], dt=5, sigma=0.1, rho=0.97, seed=16,
        truth="", want=None),
    "noise_drift": dict(   # white noise on a slow sensor drift (0.15 K, 2500 s period)
        model="two_mass", measure=["block.T"], dt=5, sigma=0.05, rho=0, seed=17,
        drift=(0.15, 2500.0), truth="", want=None),
    "gc_scale": dict(
        model="loop", measure=["jacket.T", "tank.T"], dt=10, sigma=0.1, rho=0, seed=21,
        truth="""tables:
  radiator_gc_fouled:   # 70 % of the nominal table
    x: {unit: kg/s, values: [0, 0.5, 1, 2]}
    y: {unit: W/K, values: [0, 245, 385, 560]}
components:
  radiator: {Gc: {lookup: radiator_gc_fouled, x: radiator.cold.m_flow}}
""", want=("gc_scale", "radiator", None, "scale", 0.7)),
    "thermostat_shift": dict(
        model="loop", measure=["jacket.T", "tank.T"], dt=10, sigma=0.1, rho=0, seed=22,
        truth="""components:
  thermostat: {T_open: "84 degC", T_full: "94 degC"}
""", want=("thermostat_shift", "thermostat", None, "dT", 4.0)),
    "inlet_offset": dict(
        model="loop", measure=["jacket.T", "tank.T"], dt=10, sigma=0.1, rho=0, seed=23,
        truth="""tables:
  recirculated:   # the air reaching the radiator is 6 K warmer than the ambient
    x: {unit: K, values: [200, 400]}
    y: {unit: K, values: [206, 406]}
components:
  air_in: {T: {lookup: recirculated, x: load.ambient}}
""", want=("inlet_offset", "air_in", None, "dT", 6.0)),
    "noise_loop": dict(
        model="loop", measure=["jacket.T", "tank.T"], dt=10, sigma=0.1, rho=0, seed=24,
        truth="", want=None),
}
GROUPS = {"two_mass": [k for k, c in CASES.items() if c["model"] == "two_mass"],
          "loop": [k for k, c in CASES.items() if c["model"] == "loop"]}
GROUPS["all"] = list(CASES)

results = []


def report(ok, what):
    results.append(ok)
    print(("PASS " if ok else "FAIL ") + what, flush=True)


def run(cmd, cwd):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=900)


def make_case(vtm, work, name, c):
    """Truth run + noise -> measured CSV and experiment; returns the experiment path."""
    nominal = os.path.join(HERE, c["model"] + ".yaml")
    reads = c.get("reads", {})
    traced = [reads.get(v, v) for v in c["measure"]]
    truth = os.path.join(work, name + "_truth.yaml")
    with open(truth, "w") as f:
        f.write(f"vtm: 1\nname: {name}_truth\ninclude: [{nominal}]\n{c['truth']}")
        f.write(f"outputs:\n  traces: {{file: {name}_truth.csv, interval: \"{c['dt']} s\", "
                f"variables: [{', '.join(traced)}]}}\n")
    p = run([vtm, "run", truth, "--quiet"], work)
    if p.returncode != 0:
        raise RuntimeError(f"{name}: truth run failed: {p.stderr.strip()}")
    with open(os.path.join(work, name + "_truth.csv"), newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    rng = random.Random(c["seed"])
    sigma, rho = c["sigma"], c["rho"]
    noise = [0.0] * len(traced)
    data = os.path.join(work, name + "_measured.csv")
    with open(data, "w") as f:
        f.write("t_s," + ",".join(v.replace(".", "_") + "_C" for v in c["measure"]) + "\n")
        for r in rows[1:]:
            cells = [r[0]]
            for k in range(len(traced)):
                # AR(1) with stationary standard deviation sigma (rho = 0: white)
                noise[k] = rho * noise[k] + math.sqrt(1 - rho * rho) * rng.gauss(0, sigma)
                amp, period = c.get("drift", (0.0, 1.0))
                drift = amp * math.sin(2 * math.pi * float(r[0]) / period + k)
                cells.append(f"{float(r[k + 1]) - 273.15 + noise[k] + drift:.4f}")
            f.write(",".join(cells) + "\n")
    exp = os.path.join(work, name + "_experiment.yaml")
    with open(exp, "w") as f:
        f.write(f"vtm-experiment: 1\nname: {name}\n"
                f"data: {{file: {name}_measured.csv, time: {{column: t_s, unit: s}}}}\nmeasure:\n")
        for v in c["measure"]:
            f.write(f"  {v}: {{column: {v.replace('.', '_')}_C, unit: degC, sigma: \"{sigma} K\"}}\n")
    return nominal, exp


def check_case(vtm, work, name):
    c = CASES[name]
    nominal, exp = make_case(vtm, work, name, c)
    out = os.path.join(work, name + "_diagnosed.yaml")
    p = run([vtm, "diagnose", nominal, exp, "--format", "json", "--apply", out] + c.get("args", []),
            work)
    if p.returncode != 0:
        report(False, f"{name}: vtm diagnose exit {p.returncode}: {p.stderr.strip()[:300]}")
        return
    obj = json.loads(p.stdout)
    eff = obj.get("effects", [])
    acc = [e for e in eff if e.get("accepted")]
    sigma = c["sigma"]
    if c["want"] is None:
        report(not acc, f"{name}: on noise alone {len(acc)} effects accepted (want none)"
               + (f": {acc[0]['kind']} on {acc[0]['target']} {acc[0]['params']}" if acc else ""))
        return
    kind, target, via, pname, value = c["want"]
    top = eff[0] if eff else {}
    if c.get("args") == ["--gradient", "sens"]:
        report(top.get("gradient") == "sensitivity", f"{name}: slopes from {top.get('gradient')}")
    got_via = top.get("ambient") if kind == "heat_loss" else (top.get("params") or {}).get("signal")
    ok = top.get("accepted") is True and top.get("kind") == kind and top.get("target") == target \
        and (via is None or got_via == via)
    report(ok, f"{name}: first effect {top.get('kind')} on {top.get('target')}"
               f"{' via ' + str(got_via) if via else ''} accepted={top.get('accepted')} "
               f"(want {kind} on {target}{' via ' + via if via else ''})")
    got = float((top.get("params") or {}).get(pname, float("nan")))
    report(abs(got - value) <= 0.2 * abs(value), f"{name}: {pname} {got:.5g}, truth {value:g} +- 20 %")
    after, before = float(top.get("rmse_after", 1e9)), float(obj.get("rmse_before", 0))
    report(after < 1.2 * sigma, f"{name}: rmse after {after:.4g} < 1.2 x noise {sigma:g}")
    report(before > 5 * sigma, f"{name}: rmse before {before:.4g} > 5 x noise {sigma:g}")
    p = run([vtm, "compare", out, exp, "--format", "json"], work)
    if p.returncode != 0:
        report(False, f"{name}: vtm compare on the --apply model: exit {p.returncode}: "
                      f"{p.stderr.strip()[:300]}")
        return
    cmp = json.loads(p.stdout)
    # vtm calibrate, started from diagnose's value in the --apply model, stays there: the two
    # fitters (diagnose's 1-D Gauss-Newton, calibrate's trust region) agree on the optimum
    mp = top.get("model_param")
    q = run([vtm, "calibrate", out, exp, "--param", mp, "--format", "json"], work)
    if q.returncode != 0:
        report(False, f"{name}: vtm calibrate --param {mp}: exit {q.returncode}: {q.stderr.strip()[:300]}")
    else:
        cal = json.loads(q.stdout)["params"][0]
        se = float((top.get("stderr") or {}).get(pname) or 0)
        cv = float(cal["value"])
        report(abs(cv - got) <= max(2 * se, 1e-3 * abs(got)),
               f"{name}: vtm calibrate --param {mp} gives {cv:.6g}, diagnose {got:.6g} "
               f"(stderr {se:.2g})")
    # the pooled RMSE over the measured variables (one sigma for all of them)
    n = sum(v["n"] for v in cmp["variables"])
    rmse = math.sqrt(sum(v["rmse"] ** 2 * v["n"] for v in cmp["variables"]) / n)
    final = float(obj.get("rmse_after", float("nan")))
    report(abs(rmse - final) <= 1e-4 * final + 1e-9,  # runs with sensitivities step apart
           f"{name}: vtm compare on --apply's model: rmse {rmse:.6g} = diagnose's {final:.6g}")


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 1
    vtm, work = argv[0], argv[1]
    names = []
    for a in argv[2:]:
        names += GROUPS.get(a, [a])
    for name in names:
        try:
            check_case(vtm, work, name)
        except Exception as e:  # a broken case is a failure, not a crash
            report(False, f"{name}: {e}")
    print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
