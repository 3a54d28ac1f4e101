#!/usr/bin/python3
"""Error against wall time, one point per setting, from bench_accuracy's CSV.

    /usr/bin/python3 bench/plot_accuracy.py out/accuracy/accuracy.csv [OUTDIR]

Writes OUTDIR/accuracy_<case>.png (OUTDIR defaults to the CSV's folder). The
points on the lower-left hull are the Pareto front: no other setting is both
faster and more accurate. It only reads the table; every number is computed
by bench_accuracy.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def pareto(points):
    """Indices of the points that no other point beats in both time and error."""
    front = []
    for i, (t, e) in enumerate(points):
        if not any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for t2, e2 in points):
            front.append(i)
    return sorted(front, key=lambda i: points[i][0])


def short(setting):
    """A compact point label: drop the step-count predictor, abbreviate knobs."""
    parts = [p.strip() for p in setting.split(",") if not p.strip().startswith("sqrt")]
    out = ", ".join(parts)
    for a, b in (("dt_safety ", "s="), ("alpha ", "a="), ("I ", "I="), (" (reference)", " ref"),
                 (" el/wavelength", " el/wl"), (" triangles", " tri")):
        out = out.replace(a, b)
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    path = sys.argv[1]
    outdir = sys.argv[2] if len(sys.argv) > 2 else os.path.dirname(path) or "."
    os.makedirs(outdir, exist_ok=True)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    groups = {}
    for r in rows:
        groups.setdefault((r["case"], r["quantity"]), []).append(r)
    cases = sorted({c for c, _ in groups})
    for case in cases:
        quants = [q for c, q in groups if c == case]
        fig, axes = plt.subplots(1, len(quants), figsize=(5.4 * len(quants), 4.6), squeeze=False)
        for ax, q in zip(axes[0], quants):
            g = groups[(case, q)]
            pts = []
            for r in g:
                e = float(r["error"])
                # the reference itself has error 0: show it on the floor of the axis
                pts.append((max(float(r["wall_s"]), 1e-3), max(e, 1e-6)))
            front = pareto(pts)
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], c="tab:blue", zorder=3)
            ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "--",
                    c="tab:red", label="Pareto front", zorder=2)
            for (t, e), r in zip(pts, g):
                ax.annotate(short(r["setting"]), (t, e), fontsize=6.5, xytext=(4, 3),
                            textcoords="offset points")
            sc = [float(r.get("scatter") or 0) for r in g]
            if max(sc) > 0:
                # standard error of each paired error over the ensemble of packings
                lo = [min(s_, e * 0.999) for s_, (_, e) in zip(sc, pts)]
                ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[lo, sc], fmt="none",
                            ecolor="gray", elinewidth=0.8, capsize=2, zorder=1,
                            label="standard error over %s packings" % g[0].get("seeds", "?"))
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("wall time [s] (one thread)")
            ax.set_ylabel("relative error (0 drawn at 1e-6)")
            ax.set_title(f"{case}: {q}", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8, loc="lower left")
        fig.tight_layout()
        out = os.path.join(outdir, f"accuracy_{case}.png")
        fig.savefig(out, dpi=110)
        plt.close(fig)
        print(out)


if __name__ == "__main__":
    main()
