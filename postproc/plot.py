"""Figures of `gouge analyze` (analogues of Gao et al. 2019, Figs. 2-6b).

Usage: /usr/bin/python3 plot.py RUN_DIR

It only reads what the C++ analysis wrote to RUN_DIR/analysis (CSV tables,
dipole.h5) and draws; it computes nothing beyond selecting rows to show.
Figures go to RUN_DIR/figures/. Each figure is skipped, with a note on
stderr, when its table is missing or empty.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

run = sys.argv[1]
A = os.path.join(run, "analysis")
FIG = os.path.join(run, "figures")
os.makedirs(FIG, exist_ok=True)


def table(name):
    path = os.path.join(A, name)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    out = {}
    for k in rows[0]:
        try:
            out[k] = np.array([float(r[k]) for r in rows])
        except ValueError:
            out[k] = np.array([r[k] for r in rows])
    return out


def save(fig, name):
    # Drawn beside the target and renamed: a failed write (full disk) never
    # leaves a truncated PNG under the final name.
    fig.tight_layout()
    path = os.path.join(FIG, name)
    tmp = path + ".tmp.png"
    try:
        fig.savefig(tmp, dpi=130)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.remove(tmp)
    print(path)


summary = json.load(open(os.path.join(A, "summary.json")))
V0 = summary.get("V0") or 1.0
fr = table("friction.csv")
ss = table("stick_slip.csv") or {}
ev = table("events.csv") or {}

# ---- Fig. 2: friction and mean sensor velocities --------------------------------
if fr:
    fig, ax = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    ax[0].plot(fr["t"], fr["mu"], "k-", lw=0.8)
    if ss:
        ax[0].plot(ss["t_start"], ss["mu_before"], "rv", ms=5, label="stick-slip start (drop >= %g %%)" % (100 * summary["stick_slip_threshold"]))
        ax[0].legend(loc="lower right", fontsize=8)
    if summary.get("run_in_end_s") is not None:
        ax[0].axvline(summary["run_in_end_s"], color="g", ls="--", lw=0.8,
                      label="end of run-in (plateau%s)" % ("" if summary.get("plateau_reached") else " not reached"))
        ax[0].legend(loc="lower right", fontsize=8)
    ax[0].set_ylabel("friction mu")
    ax[1].plot(fr["t"], fr["vbar_top_over_V0"], "b-", lw=0.8, label="Vbar_X^T / V0")
    ax[1].plot(fr["t"], fr["vbar_bottom_over_V0"], "r-", lw=0.8, label="Vbar_X^B / V0")
    ax[1].axhline(0.5, color="grey", ls=":", lw=0.8)
    ax[1].set_ylabel("mean sensor velocity / V0")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(fontsize=8)
    save(fig, "fig2_friction.png")

# ---- Fig. 3: dipole spectrum, band map, zoom on the largest drop -------------------
dip = os.path.join(A, "dipole.h5")
if os.path.exists(dip):
    import h5py

    with h5py.File(dip, "r") as h:
        t = h["time"][:]
        D = h["D"][:]
        band = h["band"][:]
        vT = h["v_top"][:]
        vB = h["v_bottom"][:]
    spec = table("dipole_spectrum.csv")
    cmap = ListedColormap(["white", "#9ecae1", "#fd8d3c", "#a50f15"])
    edges = summary.get("band_edges_over_V0", [1, 10, 100])
    fig, ax = plt.subplots(1, 3, figsize=(13, 4), gridspec_kw={"width_ratios": [1, 1.4, 1.4]})
    if spec:
        c = 0.5 * (spec["lo"] + spec["hi"])
        m = spec["density"] > 0
        ax[0].loglog(c[m], spec["density"][m], "k.-")
    ax[0].set_xlabel("|D| [m/s]")
    ax[0].set_ylabel("PDF")
    ax[0].set_title("spectrum of |D|")

    def bandmap(a, r0, r1, title):
        b = np.where(band[r0:r1] < 0, 0, band[r0:r1])
        a.imshow(b.T, aspect="auto", origin="lower", cmap=cmap, vmin=-0.5, vmax=3.5, interpolation="nearest",
                 extent=[t[r0], t[r1 - 1], -0.5, b.shape[1] - 0.5])
        a.set_xlabel("time [s]")
        a.set_ylabel("T sensor n")
        a.set_title(title, fontsize=9)

    bandmap(ax[1], 0, len(t), "|D| bands: >= %g, %g, %g V0" % tuple(edges))
    if ss and len(ss.get("drop_rel", [])):
        k = int(np.argmax(ss["drop_rel"]))
        t0, t1 = ss["t_start"][k], ss["t_end"][k]
        pad = max(t1 - t0, 20 * (t[1] - t[0]))
        r0 = max(0, int(np.searchsorted(t, t0 - pad)))
        r1 = min(len(t), int(np.searchsorted(t, t1 + pad)) + 1)
        bandmap(ax[2], r0, max(r1, r0 + 2), "largest drop, dmu/mu = %.3g" % ss["drop_rel"][k])
    else:
        ax[2].text(0.5, 0.5, "no stick-slip event", ha="center", transform=ax[2].transAxes)
    save(fig, "fig3_dipole.png")

    # ---- Fig. 4: a small event close up ------------------------------------------
    # A small event by the paper's definition (class "small": no drop of mu of
    # the large class inside its window, a few to tens of sensors) with a valid
    # tether; among those, the one with the most sensors.
    small = (ev["class"] == "small") & (ev["tether_valid"] > 0) if ev and "class" in ev else None
    if small is not None and small.any():
        ok = np.where(small)[0]
        k = ok[int(np.argmax(ev["sensors"][ok]))]
        dt = t[1] - t[0]
        t0, t1 = ev["t_start"][k], ev["t_end"][k]
        pad = max(3 * (t1 - t0), 10 * dt)
        r0 = max(0, int(np.searchsorted(t, t0 - pad)))
        r1 = min(len(t), int(np.searchsorted(t, t1 + pad)) + 1)
        fig, ax = plt.subplots(1, 4, figsize=(14, 3.8))
        sel = (fr["t"] >= t[r0]) & (fr["t"] <= t[r1 - 1])
        ax[0].plot(fr["t"][sel], fr["mu"][sel], "k-")
        ax[0].set_title("small event %d: dmu/mu %.2g, %d sensors, %.3g ms" % (
            k, ev["dmu_rel"][k], ev["sensors"][k], 1e3 * ev["duration"][k]), fontsize=8)
        ax[0].set_xlabel("time [s]")
        ext = [t[r0], t[r1 - 1], -0.5, D.shape[1] - 0.5]
        lim = np.nanmax(np.abs(D[r0:r1])) / V0
        im = ax[1].imshow(D[r0:r1].T / V0, aspect="auto", origin="lower", cmap="RdBu_r", vmin=-lim, vmax=lim, extent=ext)
        fig.colorbar(im, ax=ax[1], label="D / V0")
        ax[1].set_title("D(t, n), r_F = %.2f" % ev["r_F"][k], fontsize=9)
        for a, v, name in ((ax[2], vT, "V_X^T"), (ax[3], vB, "V_X^B")):
            im = a.imshow(v[r0:r1].T / V0, aspect="auto", origin="lower", cmap="viridis", extent=ext)
            fig.colorbar(im, ax=a, label=name + " / V0")
            a.set_title(name + " by sensor index", fontsize=9)
        for a in ax[1:]:
            a.set_xlabel("time [s]")
            a.set_ylabel("sensor n")
        for a in ax:
            a.locator_params(axis="x", nbins=3)
        save(fig, "fig4_event.png")

# ---- Fig. 5: PDFs of r_F (both pairings) and r_G (over distinct chains) ------------
pf, pi, pg = table("rF_pdf.csv"), table("rF_index_pdf.csv"), table("rG_pdf.csv")
xs = table("rF_xcorr.csv")
if pf or pg:
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    rf = summary.get("r_F", {})

    def stat(m, k):
        v = rf.get(m, {}).get(k)
        return np.nan if v is None else v

    for tb, col, lab, mean, sd in (
            (pf, "b", "r_F drift-corrected", stat("drift_corrected", "r_F_mean"), stat("drift_corrected", "r_F_sd")),
            (pi, "c", "r_F by index (eq. 2)", stat("index", "r_F_mean"), stat("index", "r_F_sd")),
            (pg, "r", "r_G (distinct isolated chains)", summary.get("r_G_mean"), summary.get("r_G_sd"))):
        if tb and tb["count"].sum() > 0:
            c = 0.5 * (tb["lo"] + tb["hi"])
            ax[0].step(c, tb["density"], where="mid", color=col,
                       label="%s: n = %d, mean %.2f, sd %.2f" % (lab, tb["count"].sum(), mean if mean is not None else np.nan,
                                                                sd if sd is not None else np.nan))
    ax[0].set_xlabel("r")
    ax[0].set_ylabel("PDF")
    ax[0].legend(fontsize=7)
    if xs:
        ax[1].plot(xs["r"], xs["c_drift_corrected"], "b-", label="drift-corrected")
        ax[1].plot(xs["r"], xs["c_index"], "c-", label="by index")
        ax[1].axvline(0, color="grey", lw=0.5)
        ax[1].set_xlabel("shift of -d^B onto d^T, as r = k s / H")
        ax[1].set_ylabel("mean normalised correlation (small events)")
        ax[1].set_title("estimator-free check", fontsize=9)
        ax[1].legend(fontsize=8)
    save(fig, "fig5_pdfs.png")

# ---- Fig. 6b: chain fabric by element centroid --------------------------------------
ce = table("chain_elements.csv")
if ce:
    fig, ax = plt.subplots(figsize=(10, 3))
    below = ce["above"] == 0
    ax.scatter(ce["x"][below] * 1e3, ce["y"][below] * 1e3, s=1, c="#d9d9d9")
    ab = (ce["above"] > 0) & (ce["isolated"] == 0)
    ax.scatter(ce["x"][ab] * 1e3, ce["y"][ab] * 1e3, s=2, c="k", label="above threshold")
    iso = ce["isolated"] > 0
    ax.scatter(ce["x"][iso] * 1e3, ce["y"][iso] * 1e3, s=3, c="r", label="isolated chains")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title("stress chains, frame %s (threshold %.2g Pa)" % (summary.get("chain_frame"), summary.get("chain_threshold_pa") or np.nan), fontsize=9)
    ax.legend(fontsize=7, loc="upper right", markerscale=4)
    save(fig, "fig6b_chains.png")
sg = table("sigma_spectrum.csv")
if sg:
    fig, ax = plt.subplots(figsize=(5, 4))
    c = 0.5 * (sg["lo"] + sg["hi"])
    m = sg["density"] > 0
    ax.loglog(c[m], sg["density"][m], "k.-")
    if summary.get("chain_threshold_pa"):
        ax.axvline(summary["chain_threshold_pa"], color="r", ls="--", label="threshold")
        ax.legend(fontsize=8)
    ax.set_xlabel("max principal stress, compression [Pa]")
    ax.set_ylabel("PDF")
    save(fig, "fig6a_sigma_spectrum.png")

# ---- AE: Gutenberg-Richter and cross-correlation ---------------------------------
gr = table("gr.csv")
if gr:
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.semilogy(gr["magnitude"], gr["count_at_or_above"], "k.", label="N(>= M)")
    if summary.get("b_value") is not None and np.isfinite(gr["fit"]).any():
        ax.semilogy(gr["magnitude"], gr["fit"], "r-", label="b = %.2f +- %.2f%s" % (
            summary["b_value"], summary["b_value_sigma"], ""))
    else:
        ax.set_title(summary.get("b_value_status", ""), fontsize=7)
    ax.set_xlabel("magnitude proxy log10(peak / V0) [%s]" % summary.get("ae_source"))
    ax.legend(fontsize=8)
    save(fig, "ae_gutenberg_richter.png")
xc = table("xcorr_D_farfield.csv")
if xc:
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot(xc["lag_s"], xc["c"], "k-")
    ax.set_xlabel("lag of far field behind max|D| [s]")
    ax.set_ylabel("correlation")
    save(fig, "ae_xcorr.png")

# ---- far field: simulated against the representation theorem ---------------------
fp = table("farfield_prediction.csv")
fe = table("farfield_events.csv") or {}
if fp:
    nrec = sum(1 for k in fp if k.startswith("sim_vx_"))
    fig, ax = plt.subplots(nrec, 2, figsize=(11, 2.6 * nrec), squeeze=False)
    t = fp["t"]
    # the event with the most far-field energy, for the zoom
    w = None
    if fe and len(fe.get("id", [])):
        i = int(np.nanargmax(fe["sim_energy"]))
        w = (fe["t_start"][i], fe["t_end"][i])
    for r in range(nrec):
        a = ax[r][0]
        a.plot(t * 1e3, fp["sim_vx_%d" % r], "k-", lw=0.8, label="simulated")
        a.plot(t * 1e3, fp["exact_vx_%d" % r], "r--", lw=0.7, label="G * face forces")
        a.set_ylabel("receiver %d: vx [m/s]" % r)
        a.set_xlabel("t [ms]")
        if r == 0:
            a.legend(fontsize=7)
            a.set_title("exact: xcorr %.3f, energy error %.3g (shear stage)" % (
                summary.get("farfield_prediction_xcorr") or np.nan,
                summary.get("farfield_prediction_energy_error") or np.nan), fontsize=8)
        a = ax[r][1]
        if w:
            m = (t >= w[0]) & (t <= w[1])
            for key, style, lab in (("sim", "k-", "simulated"), ("exact", "r--", "G * face forces"),
                                    ("dipole", "b-", "G * dipole field D")):
                y = fp["%s_vx_%d" % (key, r)][m]
                x = np.arange(len(y))
                if len(y) > 1:
                    y = y - np.polyval(np.polyfit(x, y, 1), x)  # detrended, as compared
                a.plot(t[m] * 1e3, y, style, lw=0.8, label=lab)
            a.set_xlabel("t [ms] (largest event, detrended)")
            if r == 0:
                a.legend(fontsize=7)
                a.set_title("D only: median over events xcorr %.2f, energy explained %.2f" % (
                    summary.get("farfield_dipole_xcorr") or np.nan,
                    summary.get("farfield_dipole_energy_fraction") or np.nan), fontsize=8)
    save(fig, "farfield_prediction.png")
