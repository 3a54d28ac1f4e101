"""meshio (Debian's python3-meshio) reads a VTU written by `gouge export` and
sees the fields and values the test expects. argv: file, nodes, triangles,
chain elements, a node index with its expected vx."""
import sys

import meshio

path, nn, ne, nchain, node, vx = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6])
m = meshio.read(path)
assert len(m.points) == nn, (len(m.points), nn)
tri = [c for c in m.cells if c.type == "triangle"]
assert sum(len(c.data) for c in tri) == ne
for k in ("velocity", "displacement"):
    assert k in m.point_data, (k, list(m.point_data))
    assert m.point_data[k].shape == (nn, 3), m.point_data[k].shape
for k in ("stress", "sigma_1", "sigma_2", "particle", "body", "chain_id"):
    assert k in m.cell_data, (k, list(m.cell_data))
assert m.cell_data["stress"][0].reshape(ne, -1).shape[1] == 9
chain = m.cell_data["chain_id"][0]
assert int((chain >= 0).sum()) == nchain, (int((chain >= 0).sum()), nchain)
assert abs(m.point_data["velocity"][node][0] - vx) <= 1e-12 * max(1.0, abs(vx)), m.point_data["velocity"][node]
print("ok")
