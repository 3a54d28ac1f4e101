"""What a failed command leaves in DIR must be valid: prints one line per
problem and exits 1 if there is any.

Usage: /usr/bin/python3 check_outputs.py DIR [--complete 0|1]

- no temporary leftovers (*.tmp, analysis.partial/);
- sensors.h5 and frames.h5, where present, open with h5py and carry the root
  attributes `complete` (with --complete, that value) and `layout_version`
  (docs/output-format.md: the current layout is 2);
- mesh.msh and every .vtu, where present, are read by meshio;
- every .csv parses, with the same number of fields on every row.
"""
import csv
import os
import sys

import h5py
import meshio

LAYOUT_VERSION = 2  # gouge/layout/layout.hpp kVersion; docs/output-format.md

d = sys.argv[1]
want = int(sys.argv[sys.argv.index("--complete") + 1]) if "--complete" in sys.argv else None
bad = []
for root, dirs, files in os.walk(d):
    for name in dirs:
        if name.endswith(".partial"):
            bad.append("leftover directory %s" % os.path.join(root, name))
    for name in files:
        p = os.path.join(root, name)
        if ".tmp" in name:
            bad.append("leftover temporary file %s" % p)
        elif name.endswith(".h5"):
            try:
                with h5py.File(p, "r") as f:
                    if name in ("sensors.h5", "frames.h5"):
                        if "complete" not in f.attrs:
                            bad.append("%s has no complete attribute" % p)
                        elif want is not None and int(f.attrs["complete"]) != want:
                            bad.append("%s: complete = %s, expected %d" % (p, f.attrs["complete"], want))
                        if int(f.attrs.get("layout_version", -1)) != LAYOUT_VERSION:
                            bad.append("%s: layout_version = %s, expected %d"
                                       % (p, f.attrs.get("layout_version"), LAYOUT_VERSION))
            except Exception as e:  # noqa: BLE001 - any failure to open is the finding
                bad.append("%s does not open: %s" % (p, e))
        elif name.endswith(".msh") or name.endswith(".vtu"):
            try:
                meshio.read(p)
            except Exception as e:  # noqa: BLE001
                bad.append("%s does not read: %s" % (p, e))
        elif name.endswith(".csv"):
            with open(p, newline="") as f:
                rows = list(csv.reader(f))
            if not rows or any(len(r) != len(rows[0]) for r in rows):
                bad.append("%s is empty or has ragged rows" % p)
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
