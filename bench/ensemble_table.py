"""Table of the contact ensemble (bench/ensemble_contact.sh): per run, from
sensors.h5, frames.h5 and analysis/summary.json; per (law, lumping), the mean
and the spread (min..max) over the seeds.

Stick phases: a frame is in stick when mu rose over the 0.1 ms before it
(loading); the sliding fraction is the share of the frame's contacts
(grain_contacts/, as the law sees them: grain contacts for "grain", triangle
pairs for "pair") at the Coulomb limit, over the stick frames of the shear
stage after the drive's ramp. Drops, on mu averaged over 0.1 ms blocks: falls of mu by at least 0.01 from a
running peak, ended by a rise of 0.005, over the same window; their size is
the fall in mu."""
import os
import sys

import h5py
import numpy as np

out, names = sys.argv[1], sys.argv[2:]


def one(d):
    S = h5py.File(os.path.join(d, "sensors.h5"), "r")
    t, st, mu = S["time"][:], S["stage"][:], S["friction"][:]
    t0 = float(S.attrs["shear_start_time"]) + 1e-3  # after the ramp
    sh = (st >= 1) & (t >= t0)
    F = h5py.File(os.path.join(d, "frames.h5"), "r")
    ft = F["frame_time"][:]
    fr, nc = [], []
    for k, tk in enumerate(ft):
        if tk < t0:
            continue
        i = np.searchsorted(t, tk)
        j = np.searchsorted(t, tk - 1e-4)
        if i >= len(t) or mu[min(i, len(t) - 1)] <= mu[j]:
            continue  # not loading: a drop or a plateau
        g = F["frames/%06d/grain_contacts" % k]
        sl = g["sliding"][:]
        if len(sl):
            fr.append(sl.mean())
            nc.append(len(sl))
    # drops: a fall of mu by >= 0.01 from a running peak, ended by a rise of
    # 0.005 above the running minimum (the zig-zag of postproc/README.md, in
    # absolute terms: mu may pass through 0 in a run-in, where relative drops
    # mean nothing)
    # on mu averaged over 0.1 ms (the samples resolve the grain transit time;
    # their sample-to-sample scatter is block vibration, not stick-slip)
    ts = t[sh]
    w = max(1, int(round(1e-4 / max(ts[1] - ts[0], 1e-12)))) if len(ts) > 1 else 1
    m = np.convolve(mu[sh], np.ones(w) / w, mode="valid")[::w]
    drops = []
    peak, low, falling = m[0], m[0], False
    for v in m[1:]:
        if not falling:
            if v > peak:
                peak = v
            elif v < peak - 0.01:
                falling, low = True, v
        else:
            if v < low:
                low = v
            elif v > low + 0.005:
                drops.append(peak - low)
                falling, peak = False, v
    if falling:
        drops.append(peak - low)
    half = sh & (t >= t[sh][0] + 0.5 * (t[sh][-1] - t[sh][0]))
    return dict(mu=float(mu[sh].mean()), mu2=float(mu[half].mean()), slide=float(np.mean(fr)) if fr else float("nan"),
                nstick=len(fr), contacts=float(np.mean(nc)) if nc else 0,
                ndrops=len(drops), maxdrop=max(drops) if drops else 0.0,
                meddrop=float(np.median(drops)) if drops else 0.0)


rows = {}
for n in names:
    law, lump, seed = n.split("-")
    try:
        rows.setdefault((law, lump), []).append(one(os.path.join(out, n)))
    except Exception as e:  # a failed run is reported, not hidden
        print("ensemble: %s: %s" % (n, e), file=sys.stderr)


def cell(v, f="%.3f"):
    v = np.array(v, float)
    return (f + " (" + f + ".." + f + ")") % (v.mean(), v.min(), v.max())


print("| contact law | lumping | runs | mean mu, shear | mean mu, second half | sliding fraction in stick | contacts per frame | drops of mu >= 0.01 | median drop | largest drop |")
print("|---|---|---|---|---|---|---|---|---|---|")
for (law, lump), rs in sorted(rows.items()):
    print("| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s |" % (
        law, lump, len(rs), cell([r["mu"] for r in rs]), cell([r["mu2"] for r in rs]),
        cell([r["slide"] for r in rs]),
        cell([r["contacts"] for r in rs], "%.1f"), cell([r["ndrops"] for r in rs], "%.1f"),
        cell([r["meddrop"] for r in rs]), cell([r["maxdrop"] for r in rs])))
