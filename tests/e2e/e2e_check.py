"""Checks a tiny.toml run directory written by e2e.sh: every file the stages
document, their layout (docs/output-format.md, postproc/README.md,
docs/mesh-format.md) and a few physical figures. Prints one line per check
and exits 1 if any fails. The HDF5 dataset paths spelled here are checked
against the tables of docs/output-format.md, so a renamed dataset fails
here as well as in the C++ tests (which use gouge/layout/layout.hpp).

Usage: /usr/bin/python3 e2e_check.py DIR
"""
import csv
import json
import os
import re
import sys

import h5py
import meshio
import numpy as np
from matplotlib import image

d = sys.argv[1]
failures = []


def check(name, cond, detail=""):
    print("%s %s%s" % ("ok  " if cond else "FAIL", name, (": " + detail) if detail else ""))
    if not cond:
        failures.append(name)
    return cond


def path(*p):
    return os.path.join(d, *p)


DOC = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs",
                        "output-format.md")).read()
used = set()


def ds(name):
    """A dataset path as this script reads it, recorded for the docs check."""
    used.add("/" + name if not name.startswith("/") else name)
    return name


# ---- files -------------------------------------------------------------------
expected = ["mesh.msh", "mesh.vtu", "packing.csv", "sensors.csv", "sensors.h5", "frames.h5",
            "analysis/summary.json", "analysis/friction.csv", "analysis/dipole.h5",
            "analysis/chains_frames.csv", "analysis/gr.csv", "fields.pvd", "render_sigma1.png",
            "figures/fig1_particles.png", "figures/fig2_friction.png"]
missing = [f for f in expected if not os.path.isfile(path(f))]
check("every documented file exists", not missing, "missing %s" % missing if missing else "")
leftovers = [os.path.join(r, f) for r, ds, fs in os.walk(d) for f in fs + ds
             if ".tmp" in f or f.endswith(".partial")]
check("no temporary leftovers", not leftovers, str(leftovers))

# ---- mesh ----------------------------------------------------------------------
m = meshio.read(path("mesh.msh"))
tri = m.cells_dict["triangle"]
nn, ne = len(m.points), len(tri)
check("mesh.msh: triangles and nodes", ne > 0 and nn > 0, "%d triangles, %d nodes" % (ne, nn))
v = meshio.read(path("mesh.vtu"))
check("mesh.vtu: same mesh, cell data body/material/particle",
      len(v.points) == nn and len(v.cells_dict["triangle"]) == ne
      and {"body", "material", "particle"} <= set(v.cell_data))
with open(path("sensors.csv")) as f:
    rows = list(csv.DictReader(f))
sides = [r["side"] for r in rows]
check("sensors.csv: 16 top, 16 bottom, 1 far-field",
      sides.count("top") == 16 and sides.count("bottom") == 16 and sides.count("farfield") == 1)

# ---- sensors.h5 ----------------------------------------------------------------
S = h5py.File(path("sensors.h5"), "r")
n = S[ds("time")].shape[0]
check("sensors.h5: complete = 1", int(S.attrs.get("complete", -1)) == 1)
check("sensors.h5: layout_version = 2", int(S.attrs.get("layout_version", -1)) == 2)
check("sensors.h5: attributes scene, dt, dt_stable, solver, shear_start_time",
      all(k in S.attrs for k in ("scene", "dt", "dt_stable", "solver", "shear_start_time")))
one_d = [ds(k) for k in ["time", "stage", "friction", "friction_upper", "friction_lower",
                         "shear_force", "normal_force", "layer_thickness",
                         "load_edge/displacement", "load_edge/velocity"]] + \
    [ds("energy/" + k) for k in ("kinetic", "elastic", "contact", "boundary_work",
                                 "damping_dissipated", "friction_dissipated")]
bad = [k for k in one_d if k not in S or S[k].shape != (n,)]
check("sensors.h5: series of shape (%d,)" % n, not bad, str(bad))
two_d = {ds("sensors/%s/%s" % (s, q)): 16 for s in ("top", "bottom") for q in ("vx", "vy", "x")}
two_d.update({ds("farfield/vx"): 1, ds("farfield/vy"): 1})
bad = [k for k, c in two_d.items() if k not in S or S[k].shape != (n, c)]
check("sensors.h5: sensor rows of shape (%d, 16) and far field (%d, 1)" % (n, n), not bad, str(bad))
t = S["time"][:]
dt_s = float(re.search(r"sensor_interval = ([0-9.eE+-]+)", S.attrs["scene"].decode()
                       if isinstance(S.attrs["scene"], bytes) else S.attrs["scene"]).group(1))
# Samples fall on the first step at or after each grid time, plus one at the
# step the run ends (solver/README.md).
step = float(S.attrs["dt"])
gaps = np.diff(t)[:-1]
check("sensors.h5: time starts at 0 on the sensor_interval grid (to within one dt)",
      t[0] == 0 and np.all(np.abs(gaps - dt_s) <= step * 1.001) and 0 < t[-1] - t[-2] <= dt_s + step,
      "interval %.3g s, dt %.3g s, %d samples to t = %.6g s" % (dt_s, step, n, t[-1]))

# ---- frames.h5 -------------------------------------------------------------------
F = h5py.File(path("frames.h5"), "r")
check("frames.h5: complete = 1", int(F.attrs.get("complete", -1)) == 1)
check("frames.h5: layout_version = 2", int(F.attrs.get("layout_version", -1)) == 2)
nf = F[ds("frame_time")].shape[0]
ok = F[ds("mesh/tri")].shape == (ne, 3) and F[ds("mesh/reference_position")].shape == (nn, 2) and \
    F[ds("mesh/body")].shape == (ne,) and F[ds("mesh/particle")].shape == (ne,)
check("frames.h5: /mesh of the mesh.msh sizes", ok)
names_b = [x.decode() for x in F[ds("mesh/body_name")][:]]
roles = dict(zip(names_b, F[ds("mesh/body_role")][:].tolist()))
check("frames.h5: body roles name the blocks (formation_upper 1, formation_lower 2, gouge 0)",
      roles.get("formation_upper") == 1 and roles.get("formation_lower") == 2
      and roles.get("gouge") == 0, str(roles))
names = sorted(F["frames"].keys())
check("frames.h5: one group per frame time", names == ["%06d" % k for k in range(nf)],
      "%d frames" % nf)
shape_ok, order_ok = True, True
for g in names:
    G = F["frames"][g]
    shape_ok &= all(G[q].shape == (nn, 2) for q in ("position", "velocity"))
    shape_ok &= G["stress"].shape == (ne, 3)
    shape_ok &= all(G[q].shape == (ne,) for q in ("sigma1", "sigma2"))
    nc = G["contacts/normal_force"].shape[0]
    shape_ok &= G["contacts/pair"].shape == (nc, 2) and G["contacts/normal"].shape == (nc, 2) and \
        all(G["contacts/" + q].shape == (nc,) for q in ("tangential_force", "sliding"))
    order_ok &= bool(np.all(G["sigma1"][:] >= G["sigma2"][:]))
for q in ("position", "velocity", "stress", "sigma1", "sigma2", "contacts/pair",
          "contacts/normal_force", "contacts/tangential_force", "contacts/normal",
          "contacts/sliding"):
    used.add("/frames/NNNNNN/" + q)
check("frames.h5: per-frame nodes, elements and contacts of the documented shapes", shape_ok)
check("frames.h5: sigma1 >= sigma2 everywhere", order_ok)

# Every dataset of both files carries the units and description attributes.
undescribed = []
for name, h in (("sensors.h5", S), ("frames.h5", F)):
    def visit(k, o, name=name):
        if isinstance(o, h5py.Dataset) and not {"units", "description"} <= set(o.attrs):
            undescribed.append("%s:/%s" % (name, k))
    h.visititems(visit)
check("every dataset has units and description attributes", not undescribed,
      str(undescribed[:5]))
undocumented = sorted(k for k in used if "| `%s` |" % k not in DOC)
check("every dataset path this script reads is in docs/output-format.md", not undocumented,
      str(undocumented))

# ---- the energy book ---------------------------------------------------------------
# gouge run prints "work W = ... ; residual R (P % of work)". The same balance
# is recomputed from sensors.h5 at every sample. The book closes to O(dt) by
# construction (solver/README.md, "Energy book"): measured 3.7e-6 of the work
# at the worst sample of this run. The bound, 1e-4 of the work, is the
# figure README.md gives for the demo; a missing or double-counted term
# (damping alone is 91 % of the work here) breaks it by orders of magnitude.
txt = open(path("run.txt")).read()
mres = re.search(r"energy \[J/m\]: work ([0-9.eE+-]+) .* residual ([0-9.eE+-]+)", txt)
check("gouge run reports the energy book", mres is not None)
if mres:
    work, res = float(mres.group(1)), float(mres.group(2))
    check("run.txt: |residual| < 1e-4 of the work", abs(res) < 1e-4 * work,
          "residual %.3g J/m of %.4g J/m (%.2g)" % (res, work, abs(res) / work))
E = {k: S["energy/" + k][:] for k in S["energy"]}
book = E["boundary_work"] - (E["kinetic"] + E["elastic"] + E["contact"] +
                             E["damping_dissipated"] + E["friction_dissipated"])
worst = np.max(np.abs(book)) / E["boundary_work"][-1]
check("sensors.h5: the book closes at every sample to < 1e-4 of the work", worst < 1e-4,
      "worst %.2g" % worst)

# ---- friction -----------------------------------------------------------------------
# tiny.toml has contact.friction_grain = friction_block = 0.3 (defaults) and
# rough (sawtooth) faces. In this run the layer moves with the lower block
# and slips along the upper face (vbar_top/V0 = 1.0, vbar_bottom/V0 = 0.006),
# so the macroscopic mu is set by the Coulomb coefficient of the grain-block
# contacts plus what riding over the sawtooth adds: measured 0.288-0.297 over
# the shear stage with the per-element time-step estimate; 0.24-0.28 (mean
# 0.27) with the static bound's step and the signed contact stiffness (also
# 0.25-0.28 at the old step, and with a 4x stiffer stick spring: neither
# change alone restores 0.29). Not every contact slides, so mu stays below
# mu_block. The band [0.22, 0.40] still rejects friction ignored (mu -> 0),
# forces counted twice (0.6) or a sign error.
J = json.load(open(path("analysis/summary.json")))
keys = ["run_complete", "samples", "sensor_pairs", "mean_mu", "stick_slip_events",
        "max_drop_rel", "vbar_top_over_V0", "vbar_bottom_over_V0", "normal_stress_over_N",
        "dipole_events", "b_value", "warnings", "vbar_top_stick_over_V0",
        "vbar_bottom_stick_over_V0", "layer_shear_rate_stick_over_V0", "stick_slip_events_5pct"]
miss = [k for k in keys if k not in J]
check("summary.json: documented keys", not miss, str(miss))
check("summary.json: run_complete true, samples and sensor pairs as in sensors.h5",
      J.get("run_complete") is True and J.get("samples") == n and J.get("sensor_pairs") == 16)
mu = J.get("mean_mu")
check("mean friction mu in [0.22, 0.40]", mu is not None and 0.22 <= mu <= 0.40, "mu = %s" % mu)
st = S["stage"][:]
fr = S["friction"][:][st >= 1]
check("sensors.h5: mu over the shear stage stays in [0.22, 0.40]",
      len(fr) > 10 and fr.min() >= 0.22 and fr.max() <= 0.40,
      "%d samples, %.3f .. %.3f" % (len(fr), fr.min(), fr.max()) if len(fr) else "no shear")
nso = J.get("normal_stress_over_N")
check("normal stress carried by the layer within 2 % of N", nso is not None and abs(nso - 1) < 0.02,
      "%.4f" % nso if nso is not None else "")

# ---- export -------------------------------------------------------------------------
pvd = open(path("fields.pvd")).read()
files = re.findall(r'file="([^"]+)"', pvd)
check("fields.pvd lists one VTU per frame", len(files) == nf and all(
    os.path.isfile(path(f)) for f in files), "%d entries" % len(files))
last = meshio.read(path(files[-1]))
check("last VTU read by meshio: nodes, cells, velocity, stress, sigma_1, chain_id",
      len(last.points) == nn and len(last.cells_dict["triangle"]) == ne
      and {"velocity", "displacement"} <= set(last.point_data)
      and {"stress", "sigma_1", "sigma_2", "particle", "body", "chain_id"} <= set(last.cell_data))
xlast = F["frames"][names[-1]]["position"][:, 0]
check("last VTU points are the last frame's positions",
      np.allclose(last.points[:, 0], xlast, rtol=0, atol=1e-12))

# ---- render -------------------------------------------------------------------------
png = path("render_sigma1.png")
img = image.imread(png)
colours = len(np.unique((img[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0))
check("render_sigma1.png: an image of some size and many colours",
      os.path.getsize(png) > 10000 and img.shape[0] >= 100 and img.shape[1] >= 100 and colours > 50,
      "%d bytes, %dx%d, %d colours" % (os.path.getsize(png), img.shape[1], img.shape[0], colours))

print("%d checks failed" % len(failures) if failures else "all checks passed")
sys.exit(1 if failures else 0)
