#!/usr/bin/python3
"""The validation scene on an ensemble of packings: per-seed figures, their spread, and pooled
distributions, from what `gouge analyze` wrote.

Usage:
  bench/validation_ensemble.py LABEL=RUN_DIR ... [--png-prefix docs/validation/validation_]

Each RUN_DIR has been through `gouge green RUN_DIR` and `gouge analyze RUN_DIR` (its
analysis/summary.json and CSV tables, postproc/README.md). Printed, as Markdown tables:

* per quantity (summary.json keys, or a figure derived from the tables, named in the table) the
  value of every run and, over the runs, the mean and the min / median / max;
* pooled over the runs: the distribution of the plateau drops' Delta mu / mu (1 % catalogue,
  stick_slip.csv), their recurrence (time between consecutive plateau drops at >= 1 % and >= 5 %),
  the small dipole events' Delta mu / mu (events.csv), r_F of the valid tethers (events.csv) and
  r_G of the distinct isolated chains (chain_tracks.csv), and a b-value (Aki 1965, as gouge
  analyze computes it: b = log10(e) / (mean(M) - M_c), sigma_b = b / sqrt(n), M_c the smallest
  magnitude) over the pooled far-field catalogues (ae_catalogue.csv) and dipole events, each cut
  at the largest of the runs' smallest magnitudes (a completeness common to all), with gouge
  analyze's reliability rule (>= 50 events spanning >= 1 decade).

Two figures derived here are checked against gouge analyze's own before anything is printed
from them (a mismatch stops the script): the count of drops >= 5 % (the zig-zag catalogue of
postproc/src/friction.cpp redone on friction.csv, whose values are rounded to 10 digits) against
`stick_slip_events_5pct`, and the stick-phase face velocities (plateau samples after the drive's
ramp outside every drop of the whole stage's 1 % catalogue, peak to trough) against `vbar_*_stick_over_V0`.

With --windows T1,T2,... it also prints, per run, what the first T seconds of shear give (a run
with a shorter run.duration records exactly that part): the drops >= 5 %, the face velocities
outside the drops, and the dipole events and their AE match rate (the latter with the full run's
thresholds, a guide only); the match rate over the full run is first checked against gouge
analyze's.

With --png-prefix P it writes P_friction.png (mu(t) of every run, drops >= 5 % marked, the
plateau's start), P_drops.png (the Delta mu / mu distribution, counts at or above each size) and
P_stick_velocities.png (the distribution of the stick samples' Vbar_T / V0 and Vbar_B / V0, the
paper's V0/2 and the demo target's band of +-0.15 V0; below, both faces' running means over time).
"""
import argparse
import csv
import json
import math
import os
import sys
import tomllib

import numpy as np


def die(msg):
    sys.exit(f"validation_ensemble: {msg}")


def read_csv(path):
    if not os.path.exists(path):
        die(f"{path} is missing: run `gouge analyze` on its run directory first")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def col(rows, name, conv=float):
    return np.array([conv(r[name]) for r in rows])


def ramp_time(run):
    """drive.ramp_time of the scene the run resolved (sensors.h5 root attribute `scene`)."""
    import h5py

    with h5py.File(os.path.join(run, "sensors.h5"), "r") as f:
        scene = f.attrs["scene"]
        # written when the run ends; gouge analyze falls back to the first shear-stage row
        shear_start = (float(np.asarray(f.attrs["shear_start_time"]).ravel()[0])
                       if "shear_start_time" in f.attrs else None)
    if isinstance(scene, bytes):
        scene = scene.decode()
    s = tomllib.loads(str(scene))
    return float(s.get("drive", {}).get("ramp_time", 0.0)), shear_start, s


def zigzag(mu, min_drop, rebound=0.005, min_mu_share=0.5):
    """The stick-slip catalogue of postproc/src/friction.cpp (analyze_friction): (peak, trough)
    index pairs of the drops >= min_drop whose peak is >= min_mu_share x the record's mean."""
    n = len(mu)
    mean = float(np.mean(mu))
    out = []
    peak = trough = 0
    dropping = False

    def close(ip, it):
        d = (mu[ip] - mu[it]) / abs(mu[ip]) if mu[ip] != 0 else 0.0
        if d >= min_drop and mu[ip] >= min_mu_share * mean:
            out.append((ip, it))

    for i in range(1, n):
        if not dropping:
            if mu[i] >= mu[peak]:
                peak = i
            elif mu[peak] > 0 and mu[i] < mu[peak] * (1 - min_drop):
                dropping = True
                trough = i
        else:
            if mu[i] < mu[trough]:
                trough = i
            elif mu[i] > mu[trough] + rebound * abs(mu[peak]):
                close(peak, trough)
                dropping = False
                peak = i
                for j in range(trough, i + 1):
                    if mu[j] >= mu[peak]:
                        peak = j
    if dropping:
        close(peak, trough)
    return out


def load(spec):
    try:
        label, run = spec.split("=", 1)
    except ValueError:
        die(f"'{spec}' is not LABEL=RUN_DIR")
    with open(os.path.join(run, "analysis", "summary.json")) as f:
        S = json.load(f)
    A = os.path.join(run, "analysis")
    fr = read_csv(os.path.join(A, "friction.csv"))
    r = {"label": label, "run": run, "S": S}
    r["t"] = col(fr, "t")
    r["mu"] = col(fr, "mu")
    r["vt"] = col(fr, "vbar_top_over_V0")
    r["vb"] = col(fr, "vbar_bottom_over_V0")
    ss = read_csv(os.path.join(A, "stick_slip.csv"))
    r["drops"] = {
        "t_start": col(ss, "t_start"),
        "t_end": col(ss, "t_end"),
        "drop_rel": col(ss, "drop_rel"),
        "phase": np.array([x["phase"] for x in ss]),
    }
    ev = read_csv(os.path.join(A, "events.csv"))
    r["events"] = ev
    r["tracks"] = read_csv(os.path.join(A, "chain_tracks.csv"))
    r["ae"] = read_csv(os.path.join(A, "ae_catalogue.csv"))
    r["ramp"], r["shear_start"], r["scene"] = ramp_time(run)
    if r["shear_start"] is None or r["shear_start"] < 0:
        r["shear_start"] = float(r["t"][0])

    # Check 1: the zig-zag redone here gives gouge analyze's count of drops >= 5 %.
    z5 = zigzag(r["mu"], 0.05)
    if len(z5) != S["stick_slip_events_5pct"]:
        die(f"{run}: the zig-zag here finds {len(z5)} drops >= 5 %, gouge analyze "
            f"{S['stick_slip_events_5pct']}: the two catalogues differ, fix this script")
    r["z5"] = z5
    # Check 2: the stick samples give gouge analyze's stick-phase face velocities.
    t = r["t"]
    lab = np.ones(len(t), dtype=bool)  # stick
    # gouge analyze labels the slip samples with the whole stage's catalogue (stick_slip.csv
    # lists the run-in's drops from it but the plateau's from a catalogue of the plateau alone)
    for i0, i1 in zigzag(r["mu"], S["stick_slip_threshold"]):
        lab[i0:i1 + 1] = False
    t_ramp_end = r["shear_start"] + r["ramp"]
    lab &= t >= t_ramp_end
    lab &= t >= S["run_in_end_s"] - 1e-9
    r["stick"] = lab
    for key, v in (("vbar_top_stick_over_V0", r["vt"]), ("vbar_bottom_stick_over_V0", r["vb"])):
        mine = float(np.mean(v[lab])) if lab.any() else math.nan
        ref = S[key]
        if ref is None or not math.isfinite(mine) or abs(mine - ref) > 2e-3:
            die(f"{run}: stick samples here give {key} = {mine:.4f}, gouge analyze {ref}: "
                "the stick phases differ, fix this script")
    if int(lab.sum()) != S["stick_samples"]:
        die(f"{run}: {int(lab.sum())} stick samples here, gouge analyze {S['stick_samples']}")
    return r


def fmt(x, nd=3):
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    if not math.isfinite(x):
        return "-"
    if x != 0 and nd > 0 and (abs(x) < 10 ** (-nd) or abs(x) >= 1e5):
        return f"{x:.{nd - 1}e}"
    return f"{x:.{nd}f}"


def get(S, key):
    v = S
    for k in key.split("."):
        if not isinstance(v, dict) or k not in v:
            return None
        v = v[k]
    return v


def spread(vals, nd=3):
    v = [float(x) for x in vals if x is not None and not isinstance(x, (str, bool))
         and math.isfinite(float(x))]
    if not v:
        return "-", "-"
    return fmt(np.mean(v), nd), f"{fmt(min(v), nd)} / {fmt(float(np.median(v)), nd)} / {fmt(max(v), nd)}"


def table(runs):
    # (row label, function of a run -> value, digits)
    def S(key):
        return lambda r: get(r["S"], key)

    def plateau_drops(r):
        d = r["drops"]
        return d["drop_rel"][d["phase"] == "plateau"]

    def recurrence(r, which):
        """median time between consecutive plateau drops (>= 1 % catalogue or >= 5 % zig-zag)."""
        t0 = r["S"]["run_in_end_s"]
        if which == 1:
            d = r["drops"]
            ts = np.sort(d["t_start"][(d["phase"] == "plateau")])
        else:
            ts = np.array([r["t"][ip] for ip, _ in r["z5"] if r["t"][ip] >= t0])
        if len(ts) < 2:
            return None
        return float(np.median(np.diff(ts)))

    def drops5_plateau(r):
        t0 = r["S"]["run_in_end_s"]
        return sum(1 for ip, _ in r["z5"] if r["t"][ip] >= t0)

    def small_median(r, key):
        v = [float(e[key]) for e in r["events"] if e["class"] == "small"]
        return float(np.median(v)) if v else None

    def small_dmu(r):
        v = [float(e["dmu_rel"]) for e in r["events"] if e["class"] == "small"]
        return float(np.median(v)) if v else None

    rows = [
        ("**run**", None, 0),
        ("run complete", S("run_complete"), 0),
        ("shear-stage samples (friction.csv rows)", lambda r: len(r["t"]), 0),
        ("shear stage [s]", lambda r: float(r["t"][-1] - r["t"][0]), 4),
        ("mean normal stress / N", S("normal_stress_over_N"), 4),
        ("**friction**", None, 0),
        ("mean mu (plateau) `mean_mu`", S("mean_mu"), 3),
        ("plateau level `plateau_level`", S("plateau_level"), 3),
        ("plateau reached", S("plateau_reached"), 0),
        ("run-in ends [s] `run_in_end_s`", S("run_in_end_s"), 4),
        ("run-in ends, shear strain `run_in_end_strain`", S("run_in_end_strain"), 3),
        ("mean mu over the run-in", S("mean_mu_run_in"), 3),
        ("plateau trend `plateau_trend`", S("plateau_trend"), 4),
        ("mu noise per sample / mu `mu_noise_rel`", S("mu_noise_rel"), 5),
        ("**stick-slip catalogue**", None, 0),
        ("drops >= 1 % on the plateau `stick_slip_events`", S("stick_slip_events"), 0),
        ("drops >= 1 % in the run-in", S("stick_slip_events_run_in"), 0),
        ("drops >= 5 %, shear stage `stick_slip_events_5pct`", S("stick_slip_events_5pct"), 0),
        ("drops >= 5 % on the plateau (zig-zag at 5 %)", drops5_plateau, 0),
        ("largest Delta mu/mu, plateau `max_drop_rel`", S("max_drop_rel"), 3),
        ("largest Delta mu/mu, shear stage `max_drop_rel_all`", S("max_drop_rel_all"), 3),
        ("median Delta mu/mu of the plateau drops >= 1 %",
         lambda r: float(np.median(plateau_drops(r))) if len(plateau_drops(r)) else None, 4),
        ("recurrence of plateau drops >= 1 %, median [s]", lambda r: recurrence(r, 1), 5),
        ("recurrence of plateau drops >= 5 %, median [s]", lambda r: recurrence(r, 5), 5),
        ("loading slope per unit strain (plateau)", S("loading_slope_per_strain"), 3),
        ("**stick phases**", None, 0),
        ("Vbar_T/V0 in stick", S("vbar_top_stick_over_V0"), 3),
        ("Vbar_B/V0 in stick", S("vbar_bottom_stick_over_V0"), 3),
        ("stick samples / plateau samples", S("stick_fraction_of_plateau"), 3),
        ("layer shear rate / V0, stick", S("layer_shear_rate_stick_over_V0"), 3),
        ("layer shear rate / V0, slip", S("layer_shear_rate_slip_over_V0"), 3),
        ("layer shear rate / V0, run-in", S("layer_shear_rate_run_in_over_V0"), 3),
        ("grain contacts at the Coulomb limit, stick", S("grain_contact_sliding_fraction_stick"), 3),
        ("grain contacts at the Coulomb limit, slip", S("grain_contact_sliding_fraction_slip"), 3),
        ("grain contacts at the Coulomb limit, run-in", S("grain_contact_sliding_fraction_run_in"), 3),
        ("**dipole field D**", None, 0),
        ("largest abs(D) / V0", S("D_max_over_V0"), 3),
        ("median D / V0 (background)", S("D_median_over_V0"), 3),
        ("noise of D / V0", S("D_noise_over_V0"), 4),
        ("event threshold / V0", S("event_threshold_over_V0"), 3),
        ("dipole events: all", S("dipole_events"), 0),
        ("dipole events: small", S("small_events"), 0),
        ("dipole events: large", S("large_events"), 0),
        ("small events: median duration / t_s (events.csv)", lambda r: small_median(r, "duration_over_ts"), 2),
        ("small events: median sensors (events.csv)", lambda r: small_median(r, "sensors"), 1),
        ("small events: median Delta mu/mu (events.csv)", small_dmu, 4),
        ("small events with a valid tether: median duration / t_s", S("small_event_duration_median_over_ts"), 2),
        ("small events with a valid tether: median sensors", S("r_F.drift_corrected.small_sensors_median"), 1),
        ("**r_F (drift-corrected pairing)**", None, 0),
        ("events with a valid tether", S("tether_events"), 0),
        ("r_F mean", S("r_F_mean"), 3),
        ("r_F sd", S("r_F_sd"), 3),
        ("r_F > 0 share", S("r_F_positive_share"), 3),
        ("r_F by cross-correlation: mean over small events", S("r_F.drift_corrected.xcorr_r_F_mean"), 3),
        ("r_F by cross-correlation: stack", S("r_F.drift_corrected.xcorr_stack_r_F"), 3),
        ("r_F index pairing: tethers", S("r_F.index.tether_events"), 0),
        ("r_F index pairing: mean", S("r_F.index.r_F_mean"), 3),
        ("**stress chains**", None, 0),
        ("chain threshold / N", S("chain_threshold_over_N"), 1),
        ("distinct isolated chains", S("isolated_chains"), 0),
        ("isolated-chain observations (chain x frame)", S("isolated_chain_observations"), 0),
        ("r_G mean (over distinct chains)", S("r_G_mean"), 3),
        ("r_G sd", S("r_G_sd"), 3),
        ("chain lifetime, median [s]", S("chain_lifetime_median_s"), 4),
        ("chains per metre (mid-layer strands)", S("chains_per_length"), 1),
        ("chains per 500 mm (the paper's ~50)", lambda r: (get(r["S"], "chains_per_length") or math.nan) * 0.5, 1),
        ("chain spacing / H", S("chain_spacing_over_H"), 3),
        ("**acoustic emission**", None, 0),
        ("far-field arrivals", S("farfield_arrivals"), 0),
        ("AE match rate", S("farfield_match_rate"), 3),
        ("AE match rate by chance: mean", S("farfield_match_rate_chance.mean"), 3),
        ("AE match rate by chance: p95", S("farfield_match_rate_chance.p95"), 3),
        ("xcorr max abs(D) vs far field", S("xcorr_D_farfield_best"), 3),
        ("xcorr max abs(D) vs far field by chance: p95", S("xcorr_D_farfield_chance.p95"), 3),
        ("**far-field prediction**", None, 0),
        ("G * face forces: xcorr (shear stage)", S("farfield_prediction_xcorr"), 4),
        ("G * face forces: energy error", S("farfield_prediction_energy_error"), 4),
        ("G * face motion: xcorr", S("farfield_face_motion_xcorr"), 4),
        ("D alone, shear stage: xcorr", S("farfield_dipole_shear_xcorr"), 3),
        ("D alone, shear stage: energy explained", S("farfield_dipole_shear_energy_fraction"), 3),
        ("tangential motion only, shear stage: energy explained", S("farfield_tangential_shear_energy_fraction"), 3),
        ("window's tangential motion only, shear stage: energy explained", S("farfield_window_shear_energy_fraction"), 3),
        ("D alone, events: xcorr (median)", S("farfield_dipole_xcorr"), 3),
        ("D alone, events: energy explained (median)", S("farfield_dipole_energy_fraction"), 3),
        ("tangential motion only, events (median)", S("farfield_tangential_energy_fraction"), 3),
        ("window's tangential motion only, events (median)", S("farfield_window_energy_fraction"), 3),
        ("events compared", S("farfield_prediction_events"), 0),
        ("kernel tail", S("farfield_kernel_tail"), 4),
        ("**b-value**", None, 0),
        ("far-field catalogue: events", S("b_value_n"), 0),
        ("far-field catalogue: span [decades]", S("b_value_span_decades"), 2),
        ("far-field b-value", S("b_value"), 2),
        ("far-field b-value sigma", S("b_value_sigma"), 2),
        ("dipole catalogue: events", S("b_value_dipole_n"), 0),
        ("dipole catalogue: span [decades]", S("b_value_dipole_span_decades"), 2),
        ("dipole b-value", S("b_value_dipole"), 2),
    ]
    labels = [r["label"] for r in runs]
    print("| quantity | " + " | ".join(labels) + " | mean | min / median / max |")
    print("|---" * (len(labels) + 3) + "|")
    for name, f, nd in rows:
        if f is None:
            print(f"| {name} |" + " |" * (len(labels) + 2))
            continue
        vals = [f(r) for r in runs]
        m, mmm = spread(vals, nd) if not any(isinstance(v, bool) for v in vals) else ("-", "-")
        print(f"| {name} | " + " | ".join(fmt(v, nd) for v in vals) + f" | {m} | {mmm} |")
    for r in runs:
        st = r["S"].get("b_value_status")
        if st:
            print(f"\n{r['label']}: b_value_status: {st}")
        ps = r["S"].get("farfield_prediction_status")
        if ps and ps != "ok":
            print(f"{r['label']}: farfield_prediction_status: {ps}")
        for w in r["S"].get("warnings", []):
            print(f"{r['label']}: warning: {w}")


def b_value(m):
    m = np.asarray(m, dtype=float)
    m = m[np.isfinite(m)]
    n = len(m)
    if n < 2:
        return n, math.nan, math.nan, math.nan
    mc = float(m.min())
    span = float(m.max() - mc)
    b = math.log10(math.e) / (float(m.mean()) - mc) if m.mean() > mc else math.nan
    return n, span, b, b / math.sqrt(n)


def pooled(runs):
    print("\n### Pooled over the runs\n")
    d = np.concatenate([r["drops"]["drop_rel"][r["drops"]["phase"] == "plateau"] for r in runs])
    print(f"plateau drops >= 1 % (stick_slip.csv): {len(d)}")
    if len(d):
        q = np.quantile(d, [0.5, 0.9, 0.99])
        print(f"  Delta mu/mu: median {q[0]:.4f}, p90 {q[1]:.4f}, p99 {q[2]:.4f}, max {d.max():.4f}")
        for th in (0.02, 0.05, 0.1, 0.2):
            print(f"  share >= {th:.2f}: {np.mean(d >= th):.4f} ({int(np.sum(d >= th))})")
    for which in (1, 5):
        iv = []
        for r in runs:
            t0 = r["S"]["run_in_end_s"]
            if which == 1:
                dd = r["drops"]
                ts = np.sort(dd["t_start"][dd["phase"] == "plateau"])
            else:
                ts = np.array([r["t"][ip] for ip, _ in r["z5"] if r["t"][ip] >= t0])
            iv.extend(np.diff(ts))
        iv = np.array(iv)
        if len(iv) >= 2:
            cv = iv.std() / iv.mean()
            print(f"recurrence of plateau drops >= {which} %: {len(iv)} intervals, mean {iv.mean():.5f} s, "
                  f"median {np.median(iv):.5f} s, p10-p90 {np.quantile(iv, 0.1):.5f}-"
                  f"{np.quantile(iv, 0.9):.5f} s, coefficient of variation {cv:.2f} "
                  "(1: Poisson-like, << 1: periodic)")
        else:
            print(f"recurrence of plateau drops >= {which} %: fewer than 2 intervals")
    sm = [float(e["dmu_rel"]) for r in runs for e in r["events"] if e["class"] == "small"]
    if sm:
        sm = np.array(sm)
        print(f"small dipole events: {len(sm)}, Delta mu/mu median {np.median(sm):.4f}, "
              f"p10-p90 {np.quantile(sm, 0.1):.4f}-{np.quantile(sm, 0.9):.4f}, "
              f"share <= 0.005: {np.mean(sm <= 0.005):.2f}")
    rf = [float(e["r_F"]) for r in runs for e in r["events"]
          if e["class"] == "small" and e["tether_valid"] == "1"]
    if rf:
        rf = np.array(rf)
        print(f"r_F (small events with a valid tether, drift-corrected): n = {len(rf)}, mean {rf.mean():.3f}, "
              f"sd {rf.std(ddof=1) if len(rf) > 1 else 0:.3f}, median {np.median(rf):.3f}, "
              f"> 0 share {np.mean(rf > 0):.2f}")
    else:
        print("r_F: no valid tether in any run")
    xc = [float(e["xc_r_F"]) for r in runs for e in r["events"]
          if e["class"] == "small" and e["xc_r_F"] not in ("nan", "")]
    xc = [x for x in xc if math.isfinite(x)]
    if xc:
        xc = np.array(xc)
        print(f"r_F by cross-correlation (small events): n = {len(xc)}, mean {xc.mean():.3f}, "
              f"sd {xc.std(ddof=1) if len(xc) > 1 else 0:.3f}, > 0 share {np.mean(xc > 0):.2f}")
    rg = np.array([float(t["r_G_mean"]) for r in runs for t in r["tracks"]])
    if len(rg):
        print(f"r_G (distinct isolated chains): n = {len(rg)}, mean {rg.mean():.3f}, "
              f"sd {rg.std(ddof=1) if len(rg) > 1 else 0:.3f}, > 0 share {np.mean(rg > 0):.2f}")
    else:
        print("r_G: no isolated chain in any run")
    # Each run's catalogue is complete above its own threshold (the noise of D, the far field's
    # MAD differ by run): pooled, the magnitudes are cut at the largest of the runs' smallest
    # magnitudes, a completeness common to all.
    def cut(per_run):
        per_run = [np.asarray(x, dtype=float) for x in per_run if len(x)]
        if not per_run:
            return []
        mc = max(float(x.min()) for x in per_run)
        return [v for x in per_run for v in x if v >= mc]

    m = cut([[float(e["magnitude"]) for e in r["ae"]] for r in runs])
    srcs = sorted({e["source"] for r in runs for e in r["ae"]})
    md = cut([[math.log10(float(e["peak_D_over_V0"])) for e in r["events"]
               if float(e["peak_D_over_V0"]) > 0] for r in runs])
    for name, mags in ((f"AE catalogues ({', '.join(srcs) or 'empty'})", m),
                       ("dipole events (M = log10 peak abs(D) / V0)", md)):
        n, span, b, sb = b_value(mags)
        ok = n >= 50 and span >= 1
        print(f"b-value over the pooled {name}: n = {n}, span {span:.2f} decades, "
              f"b = {b:.2f} +- {sb:.2f}"
              + ("" if ok else " (below gouge analyze's rule: >= 50 events spanning >= 1 decade)"))

def match_rate(te, ta, lo, hi):
    """postproc/src/ae.cpp match_rate: the share of event times te with an arrival in
    [te + lo, te + hi] (lo = -tol, hi = travel + tol: summary.json farfield_match_window_s)."""
    ta = np.sort(np.asarray(ta, dtype=float))
    if len(te) == 0:
        return math.nan
    hit = 0
    for t in te:
        k = np.searchsorted(ta, t + lo)
        if k < len(ta) and ta[k] <= t + hi:
            hit += 1
    return hit / len(te)


def windows(runs, ends):
    """What a shorter run would have given: the record of a run with a shorter run.duration is
    the first part of this one (same steps, deterministic), so the friction figures below are
    exact for such a run; the event figures use the full run's thresholds (noise of D, far-field
    arrivals), which a shorter record would measure again: a guide, not a measurement."""
    print("\n### The first T seconds of shear (what a shorter run would give)\n")
    print("| run | T [s] (V0 T [mm]) | drops >= 5 % | largest drop | Vbar_T/V0, Vbar_B/V0 outside "
          "drops >= 1 % (after the ramp) | the same over the last half of T | dipole events "
          "| AE match rate (full run's arrivals) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in runs:
        S = r["S"]
        lo, hi = S["farfield_match_window_s"]
        arrivals = [float(e["t_start"]) for e in r["ae"] if e["source"] == "farfield"]
        te_all = [float(e["t_start"]) for e in r["events"]]
        full = match_rate(te_all, arrivals, lo, hi)
        ref = S.get("farfield_match_rate")
        if ref is not None and math.isfinite(full) and abs(full - ref) > 1e-9:
            die(f"{r['run']}: the match rate here is {full}, gouge analyze {ref}")
        for T in ends:
            m = r["t"] - r["shear_start"] <= T + 1e-12
            t, mu, vt, vb = r["t"][m], r["mu"][m], r["vt"][m], r["vb"][m]
            z5 = zigzag(mu, 0.05)
            z1 = zigzag(mu, S["stick_slip_threshold"])
            big = max(((mu[a] - mu[b]) / mu[a] for a, b in z5), default=0.0)
            st = t >= r["shear_start"] + r["ramp"]
            for a, b in z1:
                st[a:b + 1] = False
            half = st & (t - r["shear_start"] >= T / 2)
            te = [x for x in te_all if x - r["shear_start"] <= T]
            mr = match_rate(te, arrivals, lo, hi)
            v0 = S["V0"]
            print(f"| {r['label']} | {T:g} ({v0 * T * 1e3:.2f}) | {len(z5)} | {big:.3f} | "
                  f"{np.mean(vt[st]):.3f}, {np.mean(vb[st]):.3f} | "
                  f"{np.mean(vt[half]):.3f}, {np.mean(vb[half]):.3f} | {len(te)} | {fmt(mr)} |")


def figures(runs, prefix):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = os.path.dirname(prefix)
    if d:
        os.makedirs(d, exist_ok=True)
    # mu(t) with the drops >= 5 % and the plateau's start
    fig, axs = plt.subplots(len(runs), 1, figsize=(8, 2.1 * len(runs) + 0.6), sharex=True, squeeze=False)
    for ax, r in zip(axs[:, 0], runs):
        t = r["t"] - r["shear_start"]
        ax.plot(t, r["mu"], lw=0.4, color="k")
        ip = [a for a, _ in r["z5"]]
        it = [b for _, b in r["z5"]]
        ax.plot(t[ip], r["mu"][ip], "v", ms=3, color="tab:red", label="drop >= 5 %: peak")
        ax.plot(t[it], r["mu"][it], "^", ms=3, color="tab:blue", label="trough")
        ax.axvline(r["S"]["run_in_end_s"] - r["shear_start"], color="tab:green", lw=0.8, ls="--",
                   label="plateau starts")
        lvl = r["S"].get("plateau_level")
        if lvl:
            ax.axhline(lvl, color="tab:green", lw=0.5, ls=":")
        ax.set_ylabel("mu")
        ax.set_title(f"{r['label']}: {len(r['z5'])} drops >= 5 %, plateau mu {fmt(r['S'].get('mean_mu'))}",
                     fontsize=8)
    axs[0, 0].legend(fontsize=7, loc="lower right")
    axs[-1, 0].set_xlabel("time since the shear start [s]  (V0 t: slip imposed by the drive)")
    fig.tight_layout()
    fig.savefig(prefix + "friction.png", dpi=90)
    plt.close(fig)

    # Delta mu/mu distribution: counts at or above each size, per run, plateau drops (>= 1 %)
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
    bins = np.logspace(-2, 0, 31)
    for r in runs:
        dd = r["drops"]
        d1 = np.sort(dd["drop_rel"][dd["phase"] == "plateau"])
        if len(d1):
            ax[0].hist(d1, bins=bins, histtype="step", label=f"{r['label']} ({len(d1)})")
            ax[1].loglog(d1[::-1], np.arange(1, len(d1) + 1), lw=0.9, label=r["label"])
    for a in ax:
        a.axvline(0.2, color="grey", ls=":", lw=0.8)
        a.axvline(0.05, color="grey", ls="--", lw=0.6)
        a.set_xlabel("Delta mu / mu (plateau drops >= 1 %)")
    ax[0].set_xscale("log")
    ax[0].set_ylabel("drops per bin")
    ax[1].set_ylabel("drops at or above")
    ax[0].legend(fontsize=7)
    ax[0].set_title("dotted: the paper's large events (~0.2); dashed: 5 %", fontsize=8)
    fig.tight_layout()
    fig.savefig(prefix + "drops.png", dpi=90)
    plt.close(fig)

    # stick-phase face velocities: their distribution, and the faces' running means over time
    fig = plt.figure(figsize=(9, 6.2))
    gs = fig.add_gridspec(2, 2)
    ax = [fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])]
    ax[1].sharey(ax[0])
    axt = fig.add_subplot(gs[1, :])
    bins = np.linspace(-0.5, 1.5, 81)
    for k, r in enumerate(runs):
        s = r["stick"]
        c = f"C{k}"
        ax[0].hist(r["vt"][s], bins=bins, histtype="step", density=True, color=c,
                   label=f"{r['label']}: mean {np.mean(r['vt'][s]):.3f}")
        ax[1].hist(r["vb"][s], bins=bins, histtype="step", density=True, color=c,
                   label=f"{r['label']}: mean {np.mean(r['vb'][s]):.3f}")
        n = max(1, len(r["t"]) // 200)
        kern = np.ones(n) / n
        t = r["t"] - r["shear_start"]
        sm_t = np.convolve(r["vt"], kern, mode="valid")
        sm_b = np.convolve(r["vb"], kern, mode="valid")
        tc = t[(n - 1) // 2:(n - 1) // 2 + len(sm_t)]
        axt.plot(tc, sm_t, lw=0.8, color=c, label=f"{r['label']}: top")
        axt.plot(tc, sm_b, lw=0.8, color=c, ls="--", label=f"{r['label']}: bottom")
        axt.axvline(r["S"]["run_in_end_s"] - r["shear_start"], color=c, lw=0.5, ls=":")
    for a, name in zip(ax, ("Vbar_T / V0", "Vbar_B / V0")):
        a.axvspan(0.35, 0.65, color="tab:green", alpha=0.15, label="V0/2 +- 0.15 V0")
        a.axvline(0.5, color="tab:green", lw=0.8)
        a.set_xlabel(f"{name} in the stick samples")
        a.legend(fontsize=7)
    ax[0].set_ylabel("probability density")
    axt.axhspan(0.35, 0.65, color="tab:green", alpha=0.15)
    axt.set_ylim(-0.3, 1.3)
    axt.set_xlabel("time since the shear start [s] (dotted: the plateau starts)")
    axt.set_ylabel("Vbar / V0 (running mean\nover 0.5 % of the record)")
    axt.legend(fontsize=6, ncol=len(runs), loc="center right")
    fig.tight_layout()
    fig.savefig(prefix + "stick_velocities.png", dpi=90)
    plt.close(fig)
    print(f"\nwrote {prefix}friction.png, {prefix}drops.png, {prefix}stick_velocities.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    ap.add_argument("--png-prefix", default=None, help="write PREFIXfriction.png, drops.png, stick_velocities.png")
    ap.add_argument("--windows", default=None,
                    help="T1,T2,...: also the figures of the first T seconds of shear (a shorter run)")
    a = ap.parse_args()
    runs = [load(s) for s in a.runs]
    table(runs)
    pooled(runs)
    if a.windows:
        windows(runs, [float(x) for x in a.windows.split(",")])
    if a.png_prefix:
        figures(runs, a.png_prefix)


if __name__ == "__main__":
    main()
