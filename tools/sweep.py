#!/usr/bin/env python3
"""Gain sweep: fly variants of a spec with `fsmc sim --json` and rank them.

How the shipped gains were tuned (README, "Tuning"). Example:

    cargo build --release -p fsmc
    tools/sweep.py specs/aerosonde_fsmc.fsmc --scenario tnl --plant full \
        --set pos.gain=40,60,90 --set pos.slope=0.5,1 --set att.slope=5,10

Keys: `<surface>.<field>` with surface one of x y z roll pitch yaw, or the
groups `pos` (x y z) and `att` (roll pitch yaw); field one of slope, gain,
scale (the fuzzy scale, the tanh eps or the sat width). An attitude gain is
given as a magnitude; each channel keeps its sign (g·k > 0). `omega` sets the
reference-filter frequency. Variants are written next to the spec (so its
plant include resolves) as `.sweep-*.fsmc` and removed afterwards.
"""
import argparse
import itertools
import json
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

GROUPS = {"pos": ["x", "y", "z"], "att": ["roll", "pitch", "yaw"]}
SURFACE = re.compile(r"(surface\s+(\w+)\s*\{)([^}]*)(\})")


def set_field(body, field, value):
    if field == "slope":
        return re.sub(r"slope\s+[-+0-9.eE]+", f"slope {value}", body)
    if field == "gain":
        def repl(m):
            sign = "-" if m.group(1) == "-" else ""
            return f"gain {sign}{abs(float(value))}"
        return re.sub(r"gain\s+([-+]?)[0-9.eE]+", repl, body)
    if field == "scale":
        body = re.sub(r"scale\s+[0-9.eE]+", f"scale {value}", body)
        body = re.sub(r"tanh\(\s*(eps\s+)?[0-9][0-9.eE+-]*", f"tanh(eps {value}", body)
        return re.sub(r"sat\(\s*(width\s+)?[0-9][0-9.eE+-]*", f"sat(width {value}", body)
    raise SystemExit(f"unknown field {field!r}")


def variant(text, assignment):
    for key, value in assignment.items():
        if key == "omega":
            text = re.sub(r"omega\s+[0-9.eE]+", f"omega {value}", text)
            continue
        target, field = key.split(".")
        names = GROUPS.get(target, [target])

        def fix(m):
            if m.group(2) in names:
                return m.group(1) + set_field(m.group(3), field, value) + m.group(4)
            return m.group(0)

        text = SURFACE.sub(fix, text)
    return text


def fly(fsmc, spec, args):
    cmd = [fsmc, "sim", spec, "--scenario", args.scenario, "--json"]
    if args.plant:
        cmd += ["--plant", args.plant]
    if args.disturbance:
        cmd += ["--disturbance"]
    out = subprocess.run(cmd, capture_output=True, text=True)
    try:
        return json.loads(out.stdout)
    except json.JSONDecodeError:
        return {"ok": False, "verdict": out.stderr.strip()[:80], "rms_m": float("inf")}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec")
    p.add_argument("--scenario", default="tnl")
    p.add_argument("--plant")
    p.add_argument("--disturbance", action="store_true")
    p.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2,...")
    p.add_argument("--fsmc", default="target/release/fsmc")
    p.add_argument("--top", type=int, default=15)
    args = p.parse_args()

    keys, values = [], []
    for s in args.set:
        k, v = s.split("=", 1)
        keys.append(k)
        values.append(v.split(","))
    base = open(args.spec).read()
    folder = os.path.dirname(os.path.abspath(args.spec))
    jobs = []
    for i, combo in enumerate(itertools.product(*values)):
        assignment = dict(zip(keys, combo))
        path = os.path.join(folder, f".sweep-{os.getpid()}-{i}.fsmc")
        with open(path, "w") as f:
            f.write(variant(base, assignment))
        jobs.append((assignment, path))
    try:
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            results = list(pool.map(lambda j: fly(args.fsmc, j[1], args), jobs))
    finally:
        for _, path in jobs:
            os.remove(path)

    rows = sorted(zip(jobs, results), key=lambda r: (not r[1].get("ok", False), r[1].get("rms_m", float("inf"))))
    print(f"{'rms [m]':>9} {'max [m]':>8} {'settle':>7} {'ci_att':>7}  ok  assignment")
    for (assignment, _), r in rows[: args.top]:
        acts = r.get("actuators", {})
        ci = max((acts[a]["chattering_index"] for a in ("aileron", "elevator", "rudder") if a in acts), default=float("nan"))
        settle = r.get("settling_time_s")
        settle = f"{settle:7.3f}" if isinstance(settle, (int, float)) else f"{str(settle)[:7]:>7}"
        print(f"{r.get('rms_m', float('nan')):9.4f} {r.get('max_e_tr_m', float('nan')):8.3f} {settle} {ci:7.3f}  "
              f"{'y' if r.get('ok') else 'n'}   {' '.join(f'{k}={v}' for k, v in assignment.items())}"
              + ("" if r.get("ok") else f"  ({r.get('verdict', '')})"))


if __name__ == "__main__":
    sys.exit(main())
