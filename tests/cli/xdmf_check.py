"""frames.xmf and contacts.xmf of a run, against frames.h5 (Debian's meshio and h5py).

usage: xdmf_check.py DIR [--exported]

- meshio's xdmf.TimeSeriesReader reads frames.xmf: the reference mesh once,
  then at three steps (first, middle, last) the time, displacement, velocity,
  sigma1, sigma2, stress, body and particle, compared value by value with the
  frame's datasets in frames.h5 (displacement = position - reference);
- contacts.xmf per frame: each line's points and values are those of the
  frame's grain contacts (centroids recomputed here from the positions,
  forces by the line's contact row), split lines come in pairs;
- with --exported, vtu/contacts_NNNNNN.vtu (gouge export) of the same frames
  holds the same lines and forces.
"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np

d = sys.argv[1]
exported = "--exported" in sys.argv[2:]
fails = []


def check(what, ok, detail=""):
    print(("ok   " if ok else "FAIL ") + what + (f" ({detail})" if detail else ""))
    if not ok:
        fails.append(what)


F = h5py.File(os.path.join(d, "frames.h5"), "r")
ref = F["mesh/reference_position"][:]
tri = F["mesh/tri"][:]
ft = F["frame_time"][:]
names = sorted(F["frames"].keys())
check("frames.h5 has frames", len(names) >= 3, f"{len(names)} frames")

with meshio.xdmf.TimeSeriesReader(os.path.join(d, "frames.xmf")) as R:
    points, cells = R.read_points_cells()
    check("mesh: reference positions", np.array_equal(points[:, :2], ref))
    check("mesh: triangles", len(cells) == 1 and cells[0].type == "triangle"
          and np.array_equal(cells[0].data, tri))
    check("one step per frame", R.num_steps == len(names), f"{R.num_steps} steps, {len(names)} frames")
    for k in sorted({0, R.num_steps // 2, R.num_steps - 1}):
        t, pd, cd = R.read_data(k)
        g = F["frames"][names[k]]
        check(f"step {k}: time", t == ft[k], f"{t} vs {ft[k]}")
        u = g["position"][:] - ref
        check(f"step {k}: displacement = position - reference, z = 0",
              pd["displacement"].shape == (len(ref), 3) and np.array_equal(pd["displacement"][:, :2], u)
              and not pd["displacement"][:, 2].any())
        check(f"step {k}: velocity, z = 0", np.array_equal(pd["velocity"][:, :2], g["velocity"][:])
              and not pd["velocity"][:, 2].any())
        for name, ds in (("sigma1", "sigma1"), ("sigma2", "sigma2"), ("stress_xx_yy_xy", "stress")):
            check(f"step {k}: {name}", np.array_equal(cd[name][0], g[ds][:]))
        for name in ("body", "particle"):
            check(f"step {k}: {name}", np.array_equal(cd[name][0], F["mesh/" + name][:]))
        moved = np.abs(u).max()
        check(f"step {k}: the step's own values (not frame 0's)",
              k == 0 or not np.array_equal(g["position"][:], F["frames"][names[0]]["position"][:]),
              f"max |u| {moved:.3g} m")

# ---- contacts.xmf -----------------------------------------------------------
root = ET.parse(os.path.join(d, "contacts.xmf")).getroot()
info = {i.get("Name"): i.get("Value") for i in root.iter("Information")}
check("contacts.xmf says complete = 1 like frames.h5",
      info.get("complete") == str(int(F.attrs["complete"])) == "1", str(info))
steps = [g for g in root.iter("Grid") if g.get("GridType") == "Uniform"]
check("contacts.xmf: one grid per frame", len(steps) == len(names))


def item(el):
    di = el.find("DataItem")
    fn, path = di.text.strip().split(":")
    with h5py.File(os.path.join(d, fn), "r") as H:
        a = H[path][()]
    dims = tuple(int(x) for x in di.get("Dimensions").split())
    assert a.shape == dims, (path, a.shape, dims)
    return a


scene = F.attrs["scene"]
scene = scene.decode() if isinstance(scene, bytes) else scene
L = 0.0
if "periodic = true" in scene:
    for line in scene.splitlines():
        if line.strip().startswith("layer_length"):
            L = float(line.split("=")[1].split("#")[0])
particle = F["mesh/particle"][:]
total_lines = split = block = 0
for k in sorted({0, len(steps) // 2, len(steps) - 1}):
    s = steps[k]
    g = F["frames"][names[k]]
    check(f"contacts step {k}: time", float(s.find("Time").get("Value")) == ft[k])
    pts = item(s.find("Geometry"))
    lines = item(s.find("Topology"))
    att = {a.get("Name"): item(a) for a in s.findall("Attribute")}
    # centroids recomputed from the positions: area-weighted triangle centroids
    pos = g["position"][:]
    npart = int(particle.max()) + 1
    X = pos[tri, 0]
    Y = pos[tri, 1]
    if L > 0:
        X = X[:, :1] + (X - X[:, :1]) - L * np.round((X - X[:, :1]) / L)
    A = 0.5 * np.abs((X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0]))
    cx, cy = X.mean(axis=1), Y.mean(axis=1)
    ok = True
    for p in range(npart):
        m = particle == p
        c0 = cx[m][0]
        ex = c0 + (cx[m] - c0) - (L * np.round((cx[m] - c0) / L) if L > 0 else 0)
        want = np.array([(A[m] * ex).sum() / A[m].sum(), (A[m] * cy[m]).sum() / A[m].sum()])
        ok &= np.allclose(pts[p, :2], want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()))
    check(f"contacts step {k}: points 0..{npart - 1} are the particle centroids", ok)
    check(f"contacts step {k}: z = 0", not pts[:, 2].any())
    gp = g["grain_contacts/particles"][:]
    gfn = g["grain_contacts/normal_force"][:]
    gft = g["grain_contacts/tangential_force"][:]
    gsl = g["grain_contacts/sliding"][:]
    c = att["contact"]
    check(f"contacts step {k}: forces and sliding are the lines' contacts'",
          np.array_equal(att["normal_force"], gfn[c]) and np.array_equal(att["tangential_force"], gft[c])
          and np.array_equal(att["sliding"], gsl[c]))
    check(f"contacts step {k}: every line starts at a centroid", (lines[:, 0] < npart).all())
    # every contact of a grain draws 1 or 2 lines; block-block contacts none
    want = sum(0 if (a < 0 and b < 0) else 1 for a, b in gp)
    have = len(np.unique(c))
    check(f"contacts step {k}: one line or a split pair per grain contact", have == want,
          f"{have} contacts drawn, {want} with a grain")
    both = (gp[c, 0] >= 0) & (gp[c, 1] >= 0)
    direct = both & (lines[:, 1] < npart)
    seg = pts[lines[direct, 1], :2] - pts[lines[direct, 0], :2]
    check(f"contacts step {k}: unsplit grain-grain lines are shorter than L/2",
          L == 0 or (np.abs(seg[:, 0]) < L / 2).all())
    # a split line: two halves of one contact, together the nearest-image segment
    halves = both & (lines[:, 1] >= npart)
    for q in np.flatnonzero(halves)[::2]:
        a0, a1 = pts[lines[q, 0], :2], pts[lines[q, 1], :2]
        b0, b1 = pts[lines[q + 1, 0], :2], pts[lines[q + 1, 1], :2]
        ok = c[q] == c[q + 1] and np.allclose(a1 - a0, -(b1 - b0), rtol=0, atol=1e-12)
        check(f"contacts step {k}: split line {q} halves mirror each other", ok)
    total_lines += len(lines)
    split += int(halves.sum()) // 2
    block += int((~both).sum())
    if exported and len(lines) == 0:  # meshio 5 cannot read a VTU without cells
        check(f"contacts_{names[k]}.vtu exists (no lines)",
              os.path.isfile(os.path.join(d, "vtu", "contacts_%06d.vtu" % int(names[k]))))
    elif exported:
        v = meshio.read(os.path.join(d, "vtu", "contacts_%06d.vtu" % int(names[k])))
        check(f"contacts_{names[k]}.vtu: the same lines and forces",
              len(v.cells_dict.get("line", [])) == len(lines)
              and np.array_equal(v.cells_dict["line"], lines)
              and np.array_equal(v.points, pts)
              and np.array_equal(v.cell_data["normal_force"][0], att["normal_force"]))
print(f"contacts checked: {total_lines} lines, {split} split at the wrap, {block} grain-block")
check("the network has lines", total_lines > 0)
sys.exit(1 if fails else 0)
