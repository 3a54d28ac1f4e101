"""meshio (Debian's python3-meshio) must read mesh.msh and mesh.vtu, and see
the same nodes, triangles, groups and sensors that gouge wrote."""
import csv
import sys

import meshio

d = sys.argv[1]
msh = meshio.read(f"{d}/mesh.msh")
vtu = meshio.read(f"{d}/mesh.vtu")

ntri_msh = sum(len(c.data) for c in msh.cells if c.type == "triangle")
ntri_vtu = sum(len(c.data) for c in vtu.cells if c.type == "triangle")
assert ntri_msh == ntri_vtu > 0, (ntri_msh, ntri_vtu)
assert len(msh.points) == len(vtu.points) > 0
for g in ("formation_upper", "formation_lower", "gouge", "drive_edge", "load_edge",
          "sensors_top", "sensors_bottom"):
    assert g in msh.field_data, f"physical group {g} missing"
for name in ("body", "material", "particle"):
    assert name in vtu.cell_data, f"cell data {name} missing"
particle = vtu.cell_data["particle"][0]
nparticles = len(set(int(p) for p in particle if p >= 0))
with open(f"{d}/packing.csv") as f:
    ndisks = sum(1 for _ in csv.DictReader(f))
assert nparticles == ndisks, (nparticles, ndisks)
with open(f"{d}/sensors.csv") as f:
    rows = list(csv.DictReader(f))
# mesh.vtu keeps gouge's node order: the CSV's node index addresses it directly.
for r in rows:
    p = vtu.points[int(r["node"])]
    assert p[0] == float(r["x"]) and p[1] == float(r["y"]), r
# meshio renumbers MSH nodes in block order, so compare the sensor point sets by
# coordinates: the vertex cells of each sensor group hold the CSV's points.
for side, group in (("top", "sensors_top"), ("bottom", "sensors_bottom")):
    want = sorted((float(r["x"]), float(r["y"])) for r in rows if r["side"] == side)
    got = []
    for block, ids in enumerate(msh.cell_sets[group]):
        if len(ids) and msh.cells[block].type == "vertex":
            for i in ids:
                node = msh.cells[block].data[i][0]
                got.append((float(msh.points[node][0]), float(msh.points[node][1])))
    assert sorted(got) == want, (side, len(got), len(want))
print(f"meshio read {len(msh.points)} nodes, {ntri_msh} triangles, {ndisks} disks, "
      f"{len(rows)} sensors: 1 passed, 0 failed")
