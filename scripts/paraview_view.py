"""A ParaView view of a shake's snapshots: the grains as spheres of their own radius, cut
away on the front half so that the tracer (or the large family) shows inside the bed, the
tracer in orange, the bed grains grey, and the container as a translucent moving wall.

Run it with ParaView's Python (Debian: `apt-get install python3-paraview`; scripts/setup.sh
installs it), to a picture:

    pvpython scripts/paraview_view.py results/default/runs/base/shake/snapshots.pvd \
        --png view.png [--time T | --frame N] [--size 900 1200]

Debian's ParaView renders through X: where there is no display, start a virtual one first
(`Xvfb :99 -nolisten tcp -noreset &` then `DISPLAY=:99 pvpython ...`). Or in the ParaView GUI:
View > Python Shell > Run Script, after setting SERIES below, which gives the same view to play
with the animation controls. The series is what `snakemake vtk` writes for a run with
run.snapshot_interval set (the default config writes one a period): a `.pvd` collection of
`grains_<step>.vtu` (points with radius, type, id, velocity) and `container_<step>.vtu`
(triangles at the floor's height), two parts of each time step, in the lab frame.

This file imports nothing of nutshake: ParaView's Python is not the project's.
"""
import argparse
import sys

from paraview import simple as pv

SERIES = "results/default/runs/base/shake/snapshots.pvd"
TRACER_TYPE = 2          # atom type 2: the tracer, or the large family of a bidisperse bed
BED_GREY = [0.72, 0.72, 0.70]
TRACER_ORANGE = [0.95, 0.45, 0.05]
WALL_BLUE = [0.35, 0.55, 0.85]


def part(reader, name: str):
    """One part (grains or container) of the collection, by its name."""
    block = pv.ExtractBlock(registrationName=name, Input=reader)
    block.Selectors = [f"/Root/{name}"]
    return pv.MergeBlocks(registrationName=f"{name} merged", Input=block)


def spheres(source, name: str):
    """Points with a radius as spheres of that radius."""
    glyph = pv.Glyph(registrationName=name, Input=source, GlyphType="Sphere")
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = 2.0                 # the sphere source has radius 0.5
    glyph.GlyphMode = "All Points"
    glyph.GlyphType.ThetaResolution = 16
    glyph.GlyphType.PhiResolution = 12
    return glyph


def build(series: str, view):
    reader = pv.PVDReader(registrationName="snapshots", FileName=series)
    grains, container = part(reader, "grains"), part(reader, "container")
    # The bed grains, the front half (y < 0) cut away; the tracer whole.
    bed = pv.Threshold(registrationName="bed grains", Input=grains, Scalars=["POINTS", "type"],
                       LowerThreshold=0, UpperThreshold=TRACER_TYPE - 0.5)
    back = pv.Clip(registrationName="back half", Input=bed, ClipType="Plane", Invert=0,
                   Crinkleclip=1)
    back.ClipType.Origin = [0.0, 0.0, 0.0]
    back.ClipType.Normal = [0.0, 1.0, 0.0]
    tracer = pv.Threshold(registrationName="tracer", Input=grains, Scalars=["POINTS", "type"],
                          LowerThreshold=TRACER_TYPE - 0.5, UpperThreshold=TRACER_TYPE + 0.5)
    shown = {}
    for source, name, colour in ((spheres(back, "bed spheres"), "bed", BED_GREY),
                                 (spheres(tracer, "tracer spheres"), "tracer", TRACER_ORANGE)):
        display = pv.Show(source, view)
        display.ColorArrayName = ["POINTS", ""]
        display.AmbientColor = display.DiffuseColor = colour
        shown[name] = display
    wall = pv.Show(container, view)
    wall.ColorArrayName = ["POINTS", ""]
    wall.AmbientColor = wall.DiffuseColor = WALL_BLUE
    wall.Opacity = 0.18
    shown["container"] = wall
    return reader, shown


def camera(view, reader) -> None:
    """A side view through the cut, the whole container in the frame."""
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    pv.ResetCamera(view)
    cam = view.GetActiveCamera()
    focal = cam.GetFocalPoint()
    distance = cam.GetDistance()
    cam.SetPosition(focal[0] + 0.25 * distance, focal[1] - distance, focal[2] + 0.15 * distance)
    cam.SetViewUp(0.0, 0.0, 1.0)
    pv.ResetCamera(view)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("series", nargs="?", default=SERIES, help="the snapshots' .pvd file")
    ap.add_argument("--png", help="render to this PNG (off screen) and exit")
    ap.add_argument("--time", type=float, help="the time to show (sqrt(d/g) since shaking began)")
    ap.add_argument("--frame", type=int, default=-1, help="the frame to show (default: last)")
    ap.add_argument("--size", type=int, nargs=2, default=[900, 1200], metavar=("W", "H"))
    args = ap.parse_args(argv)
    view = pv.CreateView("RenderView") if args.png else pv.GetActiveViewOrCreate("RenderView")
    view.ViewSize = args.size
    reader, _ = build(args.series, view)
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    t = args.time if args.time is not None else times[args.frame]
    view.ViewTime = t
    pv.GetAnimationScene().AnimationTime = t
    camera(view, reader)
    if args.png:
        pv.SaveScreenshot(args.png, view, ImageResolution=args.size)
        print(f"{args.png}: {args.series} at t = {t:g} ({len(times)} frames)")
        pv.Delete(view)
        pv.Disconnect()
    else:
        pv.Render(view)
    return 0


if __name__ == "__main__":
    sys.exit(main())
