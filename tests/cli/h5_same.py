"""Bitwise comparison of two run directories' HDF5 outputs.

usage: h5_same.py DIR_A DIR_B [FILE ...]   (default: sensors.h5 frames.h5)

Every group, dataset and attribute of each file must be in the other with
the same dtype, shape and bytes, object references (dimension scales) with
the same targets (the file bytes themselves may differ: a
resumed file was cut back and extended, which leaves HDF5 free space). Exit
0 when all match, 1 with the first differences listed.
"""
import sys

import h5py
import numpy as np


def walk(f):
    out = {}

    def visit(name, obj):
        out[name] = obj

    f.visititems(visit)
    return out


def canon(v, f):
    """A value with its object references replaced by the names they point at
    (the dimension-scale attributes DIMENSION_LIST and REFERENCE_LIST hold
    references, which compare by identity in h5py), else its bytes."""
    if isinstance(v, h5py.Reference):
        return ("ref", f[v].name if v else None)
    if isinstance(v, np.void) and v.dtype.names:
        return tuple(canon(v[n], f) for n in v.dtype.names)
    a = np.asarray(v)
    if a.dtype == object or a.dtype.names:
        return ("arr", a.dtype.names, a.shape, [canon(x, f) for x in a.ravel()])
    return (a.dtype.str, a.shape, a.tobytes())


def same_value(a, b, fa=None, fb=None):
    a, b = np.asarray(a), np.asarray(b)
    if fa is not None and (a.dtype == object or a.dtype.names):
        return a.dtype == b.dtype and a.shape == b.shape and canon(a, fa) == canon(b, fb)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def compare(pa, pb):
    errs = []
    with h5py.File(pa, "r") as A, h5py.File(pb, "r") as B:
        oa, ob = walk(A), walk(B)
        for n in sorted(set(oa) ^ set(ob)):
            errs.append("%s only in %s" % (n, pa if n in oa else pb))
        objs = [("/", A, B)] + [(n, oa[n], ob[n]) for n in sorted(set(oa) & set(ob))]
        for n, x, y in objs:
            if set(x.attrs) != set(y.attrs):
                errs.append("%s: attributes %s vs %s" % (n, sorted(x.attrs), sorted(y.attrs)))
            for k in sorted(set(x.attrs) & set(y.attrs)):
                if not same_value(x.attrs[k], y.attrs[k], A, B):
                    errs.append("%s: attribute %s differs: %r vs %r" % (n, k, x.attrs[k], y.attrs[k]))
            if isinstance(x, h5py.Dataset) != isinstance(y, h5py.Dataset):
                errs.append("%s: a dataset in one file only" % n)
            elif isinstance(x, h5py.Dataset):
                if x.dtype != y.dtype or x.shape != y.shape:
                    errs.append("%s: %s %s vs %s %s" % (n, x.dtype, x.shape, y.dtype, y.shape))
                elif not same_value(x[()], y[()]):
                    d = np.flatnonzero(np.asarray(x[()]).ravel().view(np.uint8)
                                       != np.asarray(y[()]).ravel().view(np.uint8))
                    errs.append("%s: values differ (first differing byte %d)" % (n, d[0]))
    return errs


def main():
    a, b = sys.argv[1], sys.argv[2]
    files = sys.argv[3:] or ["sensors.h5", "frames.h5"]
    errs = []
    for f in files:
        errs += ["%s: %s" % (f, e) for e in compare(a + "/" + f, b + "/" + f)]
    if errs:
        print("\n".join(errs[:20]))
        print("%d differences between %s and %s" % (len(errs), a, b))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
