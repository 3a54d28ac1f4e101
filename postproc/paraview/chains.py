"""Stress chains and the contact-force network of a gouge run in ParaView.

    pvpython postproc/paraview/chains.py DIR [--time T] [--threshold PA] [--out PNG]
    paraview --script=postproc/paraview/chains.py     (GOUGE_RUN=DIR in the environment)

Opens DIR/frames.xmf and DIR/contacts.xmf (written by `gouge run`, or by
`gouge export --xdmf DIR` for older runs) and shows, at time T (default: the
last frame):

- the grains on the deformed mesh (Warp By Vector with `displacement`), pale;
- the triangles whose largest compressive principal stress, -sigma2 (the
  paper's sigma_1 with compression positive), reaches the chain threshold
  (default 0.4 MPa, the paper's; the criterion of `gouge analyze`), coloured
  by that stress; where `gouge analyze` has run, its `chain` attribute is
  used instead (chain >= 0);
- the contact network (line cells between grain centroids) coloured by the
  normal force.

With --out (or under pvpython without a display, through xvfb-run) it saves
a PNG; in the ParaView GUI it leaves the pipeline open for exploring.
Debian's pvpython needs an X server: `xvfb-run -a pvpython ...` headless.
"""
import argparse
import os
import sys

from paraview.simple import (Calculator, ColorBy, GetActiveViewOrCreate, GetAnimationScene,
                             GetColorTransferFunction, OpenDataFile, Render, SaveScreenshot,
                             Show, Threshold, UpdatePipeline, WarpByVector)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", nargs="?", default=os.environ.get("GOUGE_RUN", "."),
                    help="run directory holding frames.xmf and contacts.xmf")
    ap.add_argument("--time", type=float, default=None, help="simulated time [s] (default: last frame)")
    ap.add_argument("--threshold", type=float, default=0.4e6,
                    help="chain threshold on -sigma2 [Pa] (default 0.4e6, the paper's)")
    ap.add_argument("--out", default=None, help="PNG to write")
    ap.add_argument("--size", default="1600x600", help="image size WxH [px]")
    a = ap.parse_args(argv)
    frames_xmf = os.path.join(a.dir, "frames.xmf")
    contacts_xmf = os.path.join(a.dir, "contacts.xmf")
    for f in (frames_xmf, contacts_xmf):
        if not os.path.isfile(f):
            sys.exit(f"chains.py: no {f} (run `gouge run`, or `gouge export --xdmf {a.dir}`)")

    frames = OpenDataFile(frames_xmf)
    contacts = OpenDataFile(contacts_xmf)
    times = list(frames.TimestepValues) if frames.TimestepValues else [0.0]
    t = times[-1] if a.time is None else min(times, key=lambda v: abs(v - a.time))
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = t
    UpdatePipeline(time=t, proxy=frames)
    UpdatePipeline(time=t, proxy=contacts)

    warped = WarpByVector(Input=frames)
    warped.Vectors = ["POINTS", "displacement"]
    comp = Calculator(Input=warped)
    comp.AttributeType = "Cell Data"
    comp.ResultArrayName = "sigma1_compression"
    comp.Function = "-sigma2"
    cell_arrays = [n for n in frames.CellData.keys()]
    chain = Threshold(Input=comp)
    if "chain" in cell_arrays:
        # gouge analyze's chains of this frame: every chain triangle
        chain.Scalars = ["CELLS", "chain"]
        chain.LowerThreshold = 0
        chain.UpperThreshold = 1e9
    else:
        chain.Scalars = ["CELLS", "sigma1_compression"]
        chain.LowerThreshold = a.threshold
        chain.UpperThreshold = 1e300
    chain.ThresholdMethod = "Between"

    w, h = (int(v) for v in a.size.split("x"))
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [w, h]
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.OrientationAxesVisibility = 0
    view.ViewTime = t

    d0 = Show(comp, view)
    ColorBy(d0, None)
    d0.AmbientColor = d0.DiffuseColor = [0.93, 0.91, 0.86]
    d1 = Show(chain, view)
    ColorBy(d1, ("CELLS", "sigma1_compression"))
    lut = GetColorTransferFunction("sigma1_compression")
    lut.ApplyPreset("Reds", True)
    d1.RescaleTransferFunctionToDataRange(True, False)
    d1.SetScalarBarVisibility(view, True)
    d2 = Show(contacts, view)
    ColorBy(d2, ("CELLS", "normal_force"))
    nlut = GetColorTransferFunction("normal_force")
    nlut.ApplyPreset("Viridis (matplotlib)", True)
    d2.RescaleTransferFunctionToDataRange(True, False)
    d2.LineWidth = 3.0
    d2.SetScalarBarVisibility(view, True)

    view.InteractionMode = "2D"
    view.ResetCamera()
    Render(view)
    if a.out:
        SaveScreenshot(a.out, view, ImageResolution=[w, h])
        print(f"chains.py: wrote {a.out} (t = {t:.6g} s)")


if __name__ == "__main__":
    main(sys.argv[1:])
