#!/usr/bin/python3
"""Does the layer stick or creep? Runs compared at equal drive displacement.

Usage:
  bench/validation_compare.py LABEL=RUN_DIR=SCENE.toml ... [--window U0,U1] [--png OUT.png]

Each RUN_DIR has been through `gouge analyze` (its analysis/friction.csv).
The drive displacement of a sample is u_d = integral of the drive velocity
from the start of shear (the first row of friction.csv), with the scene's
(1 - cos) ramp of drive.ramp_time: u_d = V0 (tau/2 - T sin(pi tau/T) / (2 pi))
during the ramp, V0 (tau - T/2) after it. Runs with different V0 are compared
at the same u_d, i.e. the same imposed slip, not the same time.

Printed per run, over the samples with U0 <= u_d < U1 [m]: the mean mu, the
mean face velocities Vbar_T / V0, Vbar_B / V0 and the layer's mean shear
rate (Vbar_T - Vbar_B) / V0 (0: the layer sticks and the blocks take up the
drive; 1: it shears at the drive's rate); then, of that rate smoothed over
--smooth metres of drive displacement (the same displacement for every V0),
the median and the share of the window below --stick-below (how much of it
the layer spends nearly stuck). The figure shows mu and the layer
shear rate (running mean over 1 % of each record) against u_d.
"""
import argparse
import csv
import math
import sys
import tomllib


def drive_displacement(tau, v0, ramp):
    if ramp > 0 and tau < ramp:
        return v0 * (tau / 2 - ramp * math.sin(math.pi * tau / ramp) / (2 * math.pi))
    return v0 * (tau - ramp / 2)


def load(spec):
    try:
        label, run, scene = spec.split("=", 2)
    except ValueError:
        sys.exit(f"validation_compare: '{spec}' is not LABEL=RUN_DIR=SCENE.toml")
    with open(scene, "rb") as f:
        s = tomllib.load(f)
    v0 = s["drive"]["velocity"]
    ramp = s["drive"].get("ramp_time", 0.0)
    t, mu, vt, vb = [], [], [], []
    with open(f"{run}/analysis/friction.csv") as f:
        for r in csv.DictReader(f):
            t.append(float(r["t"]))
            mu.append(float(r["mu"]))
            vt.append(float(r["vbar_top_over_V0"]))
            vb.append(float(r["vbar_bottom_over_V0"]))
    if not t:
        sys.exit(f"validation_compare: {run}/analysis/friction.csv has no rows")
    ud = [drive_displacement(x - t[0], v0, ramp) for x in t]
    return {"label": label, "ud": ud, "mu": mu, "vt": vt, "vb": vb}


def running_mean(v, n):
    out, s = [], 0.0
    for i, x in enumerate(v):
        s += x
        if i >= n:
            s -= v[i - n]
        out.append(s / min(i + 1, n))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR=SCENE.toml")
    ap.add_argument("--window", default=None, help="U0,U1: drive displacement window [m]")
    ap.add_argument("--png", default=None)
    ap.add_argument("--smooth", type=float, default=2e-6,
                    help="running mean of the shear rate over this drive displacement [m]")
    ap.add_argument("--stick-below", type=float, default=0.25,
                    help="a smoothed shear rate below this (/ V0) counts as nearly stuck")
    a = ap.parse_args()
    runs = [load(s) for s in a.runs]
    if a.window:
        u0, u1 = (float(x) for x in a.window.split(","))
        print(f"window {u0 * 1e3:.3f}-{u1 * 1e3:.3f} mm of drive displacement")
        print("run | samples | mean mu | Vbar_T/V0 | Vbar_B/V0 | (Vbar_T - Vbar_B)/V0 | "
              f"smoothed rate: median, share < {a.stick_below}")
        for r in runs:
            idx = [i for i, u in enumerate(r["ud"]) if u0 <= u < u1]
            if not idx:
                print(f"{r['label']} | 0 | - | - | - | - (the run ends before the window)")
                continue
            n = len(idx)
            m = sum(r["mu"][i] for i in idx) / n
            vt = sum(r["vt"][i] for i in idx) / n
            vb = sum(r["vb"][i] for i in idx) / n
            ud = r["ud"]
            du = (ud[-1] - ud[0]) / max(1, len(ud) - 1)
            k = max(1, int(round(a.smooth / du))) if du > 0 else 1
            sm = running_mean([x - y for x, y in zip(r["vt"], r["vb"])], k)
            w = sorted(sm[i] for i in idx)
            low = sum(1 for x in w if x < a.stick_below) / n
            print(f"{r['label']} | {n} | {m:.3f} | {vt:.3f} | {vb:.3f} | {vt - vb:.3f} | "
                  f"{w[n // 2]:.3f}, {low:.2f}")
    if a.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
        for r in runs:
            u = [x * 1e3 for x in r["ud"]]
            n = max(1, len(u) // 100)
            ax[0].plot(u, r["mu"], lw=0.6, label=r["label"])
            rate = [x - y for x, y in zip(r["vt"], r["vb"])]
            ax[1].plot(u, running_mean(rate, n), lw=0.8, label=r["label"])
        ax[0].set_ylabel("friction mu")
        ax[0].legend(fontsize=7)
        ax[1].axhline(0, color="grey", lw=0.5, ls=":")
        ax[1].axhline(1, color="grey", lw=0.5, ls=":")
        ax[1].set_ylabel("(Vbar_T - Vbar_B) / V0")
        ax[1].set_xlabel("drive displacement [mm]")
        ax[1].set_title("layer shear rate (0: sticks, 1: shears at the drive rate)", fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=90)
        print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
