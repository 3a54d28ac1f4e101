#!/usr/bin/env python3
"""Stick-phase sensor velocities, stick-slip drops and far-field spectra of
analysed demo runs (docs/solver-notes.md, "Truncated blocks").

usage: bench/demo_compare.py RUN_DIR [RUN_DIR ...] [--png out.png]

Each RUN_DIR holds a `gouge run` output analysed by `gouge analyze`
(sensors.h5, analysis/friction.csv, analysis/stick_slip.csv). Per run it
prints:
  - stick-phase mean Vbar_T / V0 and Vbar_B / V0: the shear-stage samples
    after the drive ramp and outside every catalogued drop (t_start..t_end of
    analysis/stick_slip.csv, drops >= 1 %);
  - the number of drops with Delta mu / mu >= 5 %;
  - the far-field amplitude spectrum (|FFT| of vx and vy, Hann window, the
    shear stage after the ramp, summed over the far-field sensors): the three
    strongest peaks and the share of the spectral power per band.
Needs numpy and h5py (python3-h5py, python3-numpy); matplotlib for --png.
"""
import csv
import sys

import h5py
import numpy as np

BANDS = [(0, 500), (500, 2000), (2000, 5000), (5000, 20000), (20000, 1e9)]


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def scene_value(run, key, default):
    # a flat "key = value" lookup in the run's resolved scene (the h5 attribute)
    with h5py.File(f"{run}/sensors.h5", "r") as f:
        for k in ("scene", "scene_toml"):
            if k in f.attrs:
                txt = f.attrs[k]
                txt = txt.decode() if isinstance(txt, bytes) else str(txt)
                sec = ""
                for line in txt.splitlines():
                    line = line.strip()
                    if line.startswith("["):
                        sec = line.strip("[]")
                    elif "=" in line and f"{sec}.{line.split('=')[0].strip()}" == key:
                        return float(line.split("=")[1].split("#")[0])
    return default


def analyse(run):
    fr = read_csv(f"{run}/analysis/friction.csv")
    ev = read_csv(f"{run}/analysis/stick_slip.csv")
    t = np.array([float(r["t"]) for r in fr])
    vt = np.array([float(r["vbar_top_over_V0"]) for r in fr])
    vb = np.array([float(r["vbar_bottom_over_V0"]) for r in fr])
    ramp = scene_value(run, "drive.ramp_time", 5e-3)
    keep = t >= t[0] + ramp
    for e in ev:
        keep &= ~((t >= float(e["t_start"])) & (t <= float(e["t_end"])))
    drops5 = sum(1 for e in ev if float(e["drop_rel"]) >= 0.05)
    with h5py.File(f"{run}/sensors.h5", "r") as f:
        time = f["time"][:]
        stage = f["stage"][:]
        sel = (stage == 1) & (time >= t[0] + ramp)
        vx = f["farfield/vx"][:][sel]
        vy = f["farfield/vy"][:][sel]
    dt = np.median(np.diff(time[sel]))
    n = vx.shape[0]
    w = np.hanning(n)
    freq = np.fft.rfftfreq(n, dt)
    amp = np.zeros_like(freq)
    for v in (vx, vy):
        for k in range(v.shape[1]):
            amp += np.abs(np.fft.rfft((v[:, k] - v[:, k].mean()) * w)) * dt
    power = amp**2
    tot = power[1:].sum()
    shares = [power[(freq >= a) & (freq < b)].sum() / tot for a, b in BANDS]
    # strongest local maxima above 50 Hz
    pk = [i for i in range(1, len(amp) - 1) if amp[i] > amp[i - 1] and amp[i] >= amp[i + 1]]
    pk = sorted((i for i in pk if freq[i] > 50), key=lambda i: -amp[i])[:3]
    return {
        "run": run,
        "stick_share": keep.mean(),
        "vt": vt[keep].mean(),
        "vb": vb[keep].mean(),
        "vt_med": np.median(vt[keep]),
        "vb_med": np.median(vb[keep]),
        "drops5": drops5,
        "drops1": len(ev),
        "peaks": [(freq[i], amp[i]) for i in sorted(pk)],
        "shares": shares,
        "rms": np.sqrt(np.mean(vx**2 + vy**2)),
        "freq": freq,
        "amp": amp,
    }


def main(argv):
    png = None
    if "--png" in argv:
        i = argv.index("--png")
        png = argv[i + 1]
        argv = argv[:i] + argv[i + 2 :]
    res = [analyse(r) for r in argv]
    band_names = ["<0.5", "0.5-2", "2-5", "5-20", ">20"]
    for r in res:
        print(f"{r['run']}:")
        print(
            f"  stick phase ({100 * r['stick_share']:.0f} % of the samples after the ramp): "
            f"Vbar_T/V0 = {r['vt']:.3f}, Vbar_B/V0 = {r['vb']:.3f} "
            f"(medians {r['vt_med']:.3f}, {r['vb_med']:.3f})"
        )
        print(f"  drops: {r['drops1']} >= 1 %, {r['drops5']} >= 5 %")
        print(
            "  far field: rms speed %.3g m/s; peaks %s Hz; power share per band [kHz] %s"
            % (
                r["rms"],
                ", ".join(f"{f:.0f}" for f, _ in r["peaks"]),
                ", ".join(f"{n}: {100 * s:.0f} %" for n, s in zip(band_names, r["shares"])),
            )
        )
    if png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        for r in res:
            ax.loglog(r["freq"][1:], r["amp"][1:], lw=0.8, label=r["run"])
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("far-field |FFT(v)| [m]")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(png, dpi=120)
        print(f"wrote {png}")


if __name__ == "__main__":
    main(sys.argv[1:])
