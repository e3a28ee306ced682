#!/usr/bin/env python3
"""Peak end-effector deviation of the Stay experiment against odometry delay, base speed and
estimator: runs `mmca run examples/stay/stay.mmca --format json` over the grid and prints the
Markdown table of docs/runtime.md.

  bench/runtime/deviation_table.py [--mmca build/bin/mmca] [--noise 0.002]

Every number comes from one simulated run (deterministic: same inputs, same table)."""
import argparse
import json
import subprocess
import sys

DELAYS_MS = [0, 25, 50, 100, 200]
CASES = [("translate", 0.1, "m/s"), ("translate", 0.2, "m/s"), ("rotate", 0.2, "rad/s"),
         ("rotate", 0.4, "rad/s")]
ESTIMATORS = ["none", "predict", "kalman"]


def run(mmca, scenario, speed, delay_ms, estimator, noise):
    cmd = [mmca, "run", "examples/stay/stay.mmca", "--scenario", scenario, "--speed", str(speed),
           "--odometry-delay", str(delay_ms / 1000.0), "--estimator", estimator, "--format", "json"]
    if noise > 0:
        cmd += ["--sim", f"odometry_noise_xy={noise}", "--sim", f"odometry_noise_th={noise}"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    j = json.loads(out)
    if j["stop_reason"] != "duration":
        raise SystemExit(f"{' '.join(cmd)}: stopped early ({j['stop_reason']})")
    return j["peak_deviation_mm"], j["rms_deviation_mm"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mmca", default="build/bin/mmca")
    ap.add_argument("--noise", type=float, default=0.0,
                    help="odometry noise per sample (m and rad, one sigma)")
    args = ap.parse_args()
    print("| scenario | base speed | odometry delay | none: peak / RMS (mm) | predict: peak / RMS (mm)"
          " | kalman: peak / RMS (mm) | reduction of the peak (none / best) |")
    print("|---|---|---|---|---|---|---|")
    for scenario, speed, unit in CASES:
        for d in DELAYS_MS:
            res = {e: run(args.mmca, scenario, speed, d, e, args.noise) for e in ESTIMATORS}
            best = min(res["predict"][0], res["kalman"][0])
            cells = " | ".join(f"{res[e][0]:.1f} / {res[e][1]:.2f}" for e in ESTIMATORS)
            print(f"| {scenario} | {speed} {unit} | {d} ms | {cells} | {res['none'][0] / best:.1f}x |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
