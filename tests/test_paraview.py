"""The ParaView view (scripts/paraview_view.py) with a real ParaView: a bed of grains on a
lattice in a cylinder, with the tracer inside it and rising over three frames, written as a
snapshot series by the project's own writer (nutshake.figures.vtk.dump_to_pvd), loaded by
`pvpython` off screen and rendered to PNG. Checked: the picture is not blank (the bed's grey
spheres fill a good part of it), the tracer shows in orange through the cut-away, and it sits
higher in the picture at the last frame than at the first: the series is read as a series.

ParaView comes from Debian (`python3-paraview`, installed by scripts/setup.sh); without a
display the test starts a virtual one (Xvfb) for pvpython. Where pvpython is missing it skips with the reason, and
fails in CI (.ci/run sets CI), where the set-up installs it.
"""
import math
import os
import shutil
import subprocess
import time
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from conftest import unavailable
from nutshake.derive.vibration import derive_vibration
from nutshake.figures import vtk

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "paraview_view.py"
pytestmark = pytest.mark.engine

RADIUS, TRACER_RADIUS, CYLINDER = 0.5, 1.5, 10.0


def pvpython() -> str:
    exe = shutil.which("pvpython")
    if exe is None:
        unavailable("ParaView's pvpython is not installed (Debian: apt-get install "
                    "python3-paraview xvfb)")
    return exe


@pytest.fixture(scope="module")
def display():
    """The X display pvpython renders on (Debian's ParaView renders through X): the session's
    own, or a virtual one (Xvfb) started here and stopped after the tests."""
    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"]
        return
    if shutil.which("Xvfb") is None:
        unavailable("no display and no Xvfb to render ParaView's view off screen "
                    "(apt-get install xvfb)")
    number = next(n for n in range(90, 200) if not Path(f"/tmp/.X11-unix/X{n}").exists()
                  and not Path(f"/tmp/.X{n}-lock").exists())
    # -noreset: by default Xvfb resets when its last client leaves, and a pvpython that
    # connects during the reset aborts ("bad X server connection"; 1 start in 10 here).
    server = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1280x1024x24",
                               "-nolisten", "tcp", "-noreset"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        # Ready when it answers an X11 connection set-up (its socket appears before that).
        for _ in range(300):
            if x_server_answers(Path(f"/tmp/.X11-unix/X{number}")):
                break
            if server.poll() is not None:
                pytest.fail(f"Xvfb :{number} exited with {server.returncode}")
            time.sleep(0.1)
        else:
            pytest.fail(f"Xvfb :{number} did not answer within 30 s")
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)


def x_server_answers(socket_path: Path) -> bool:
    """True if the X server on ``socket_path`` accepts a connection: the X11 set-up request
    (little-endian, protocol 11.0, no authorisation) answered with Success (1)."""
    import socket
    if not socket_path.exists():
        return False
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
        sock.settimeout(2.0)
        try:
            sock.connect(str(socket_path))
            sock.sendall(b"l\x00\x0b\x00\x00\x00\x00\x00\x00\x00\x00\x00")
            return sock.recv(1) == b"\x01"
        except OSError:
            return False


def bed_grains(tracer_z: float) -> list[tuple]:
    """A simple-cubic lattice of grains filling the cylinder to 8 d, leaving room for the
    tracer at ``tracer_z``; the tracer itself (type 2)."""
    grains = [(0.0, 0.0, tracer_z, 2, TRACER_RADIUS)]
    for z in np.arange(RADIUS, 8.0, 2 * RADIUS):
        for x in np.arange(-4.5, 4.6, 2 * RADIUS):
            for y in np.arange(-4.5, 4.6, 2 * RADIUS):
                if math.hypot(x, y) > 0.5 * CYLINDER - RADIUS:
                    continue
                if math.dist((x, y, z), (0.0, 0.0, tracer_z)) < TRACER_RADIUS + RADIUS:
                    continue
                grains.append((x, y, z, 1, RADIUS))
    return grains


def write_dump(path: Path, heights: list[float]) -> None:
    frames = []
    for k, tz in enumerate(heights):
        grains = bed_grains(tz)
        rows = [f"{i + 1} {t} {x:.4f} {y:.4f} {z:.4f} 0 0 0 {r}"
                for i, (x, y, z, t, r) in enumerate(grains)]
        frames.append("\n".join(
            ["ITEM: TIMESTEP", str(1000 * (k + 1)), "ITEM: NUMBER OF ATOMS", str(len(rows)),
             "ITEM: BOX BOUNDS ff ff ff", "-6 6", "-6 6", "-1 30",
             "ITEM: ATOMS id type x y z vx vy vz radius", *rows]) + "\n")
    path.write_text("".join(frames))


def scene() -> dict:
    return {"scene": "tracer",
            "container": {"diameter": CYLINDER, "radius": 0.5 * CYLINDER, "height": 20.0,
                          "mesh_segments": 32, "lid": False, "walls": "mesh"},
            "vibration": derive_vibration({"frame": "lab", "law": "cosine", "amplitude": 1.0,
                                           "frequency": 0.25, "gamma": None, "phase": 0.0}),
            "shake": {"timestep": 0.001}}


def orange(image: np.ndarray) -> np.ndarray:
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (r > 0.6) & (g > 0.15) & (g < 0.6) & (b < 0.3)


def render(series: Path, out: Path, frame: int, display: str) -> np.ndarray:
    proc = subprocess.run([pvpython(), str(SCRIPT), str(series), "--png", str(out),
                           "--frame", str(frame), "--size", "400", "600"],
                          capture_output=True, text=True, timeout=300,
                          env={**os.environ, "DISPLAY": display})
    # The cause comes first in ParaView's stderr, its stack trace after.
    assert proc.returncode == 0, proc.stdout[-1000:] + proc.stderr[:2500]
    assert out.exists(), proc.stdout + proc.stderr
    return mpimg.imread(out)[..., :3]


def test_the_paraview_view_renders_the_series(tmp_path, display):
    dump = tmp_path / "snapshots.dump"
    write_dump(dump, [2.0, 4.0, 6.5])
    series = tmp_path / "snapshots.pvd"
    times = vtk.dump_to_pvd(dump, scene(), series)
    assert len(times) == 3
    first = render(series, tmp_path / "first.png", 0, display)
    last = render(series, tmp_path / "last.png", -1, display)
    for image in (first, last):
        assert image.shape[:2] == (600, 400)
        background = np.all(image > 0.97, axis=-1)
        assert background.mean() < 0.9, "the picture is blank"
        grey = (np.ptp(image, axis=-1) < 0.08) & (image.mean(axis=-1) < 0.9) & (
            image.mean(axis=-1) > 0.2)
        assert grey.mean() > 0.05, "no bed grains in the picture"
        assert orange(image).sum() > 50, "no tracer in the picture"
    # The tracer 4.5 d higher at the last frame: higher in the picture (rows count down).
    rows_first = np.nonzero(orange(first))[0].mean()
    rows_last = np.nonzero(orange(last))[0].mean()
    assert rows_last < rows_first - 20, (rows_first, rows_last)
