"""sensors.h5 as labelled arrays: every dataset has `units` and `description`
(h5py), and xarray (through h5netcdf or netCDF4) sees the dimension scales:
the series over `time`, the sensor tables over (`time`, `sensor`), with the
values of the file. Exit 77 (skipped) when xarray or both engines are missing.

usage: sensors_xarray.py RUN_DIR
"""
import os
import sys

import h5py
import numpy as np

path = os.path.join(sys.argv[1], "sensors.h5")
fails = []


def check(what, ok, detail=""):
    print(("ok   " if ok else "FAIL ") + what + (f" ({detail})" if detail else ""))
    if not ok:
        fails.append(what)


with h5py.File(path, "r") as S:
    names = []
    S.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
    missing = [n for n in names if "units" not in S[n].attrs or "description" not in S[n].attrs]
    check(f"all {len(names)} datasets have units and description", not missing, ", ".join(missing))
    check("/time is a dimension scale", h5py.h5ds.is_scale(S["time"].id))
    check("/sensor is a dimension scale", "sensor" in S and h5py.h5ds.is_scale(S["sensor"].id))
    check("/friction's axis is /time", S["friction"].dims[0][0] == S["time"])
    check("/sensors/top/vx's axes are /time and /sensor",
          S["sensors/top/vx"].dims[0][0] == S["time"] and S["sensors/top/vx"].dims[1][0] == S["sensor"])
    ref = {n: S[n][()] for n in ("time", "friction", "sensors/top/vx", "energy/kinetic")}

try:
    import xarray as xr
except ImportError:
    print("SKIP: python3-xarray is not installed (apt-get install python3-xarray python3-h5netcdf); "
          "the h5py checks above ran")
    sys.exit(77 if not fails else 1)
engine = None
for e in ("h5netcdf", "netcdf4"):
    try:
        __import__("h5netcdf" if e == "h5netcdf" else "netCDF4")
        engine = e
        break
    except ImportError:
        pass
if engine is None:
    print("SKIP: xarray has no HDF5 engine (python3-h5netcdf or python3-netcdf4)")
    sys.exit(77 if not fails else 1)
print(f"xarray {xr.__version__}, engine {engine}")
root = xr.open_dataset(path, engine=engine)
check("xarray: friction over time", root["friction"].dims == ("time",), str(root["friction"].dims))
check("xarray: time is a coordinate with the file's values",
      "time" in root.coords and np.array_equal(root["time"].values, ref["time"]))
check("xarray: friction values", np.array_equal(root["friction"].values, ref["friction"]))
check("xarray: units attribute", str(root["friction"].attrs.get("units")) in ("1", "b'1'"))
check("xarray: sensor is a coordinate", "sensor" in root.coords, str(list(root.coords)))
# A group's variables name the root's dimensions; its coordinates are the root's.
top = xr.open_dataset(path, engine=engine, group="sensors/top")
top = top.assign_coords(time=root["time"], sensor=root["sensor"])
check("xarray: sensors/top/vx over (time, sensor)", top["vx"].dims == ("time", "sensor"), str(top["vx"].dims))
check("xarray: sensors/top/vx values", np.array_equal(top["vx"].values, ref["sensors/top/vx"]))
en = xr.open_dataset(path, engine=engine, group="energy")
check("xarray: energy/kinetic over time", en["kinetic"].dims == ("time",), str(en["kinetic"].dims))
# a labelled selection: the sample nearest t = 1 ms of sensor 3
t = float(root["time"].sel(time=1e-3, method="nearest"))
v = float(top["vx"].sel(time=1e-3, sensor=3, method="nearest"))
i = int(np.argmin(np.abs(ref["time"] - 1e-3)))
check("xarray: .sel(time=1e-3, sensor=3) picks the file's value", t == ref["time"][i]
      and v == ref["sensors/top/vx"][i, 3])
sys.exit(1 if fails else 0)
