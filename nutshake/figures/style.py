"""The figures' common style: matplotlib without a display (Agg), imported once here, and the
record of the scene a figure was drawn from."""
from typing import Iterable, Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plt", "scene_metadata"]


def scene_metadata(hashes: Mapping[str, str] | Iterable[tuple[str, str]] | str | None) -> dict:
    """PNG text chunks naming the scene a figure was drawn from (the ``scene_hash`` its rows
    carry, :func:`nutshake.derive.scene.scene_hash`): one hash, or run -> hash for a figure of
    several runs. Read them back with ``PIL.Image.open(png).text["Scene"]``."""
    if hashes is None or isinstance(hashes, str):
        words = hashes or "unknown"
    else:
        pairs = hashes.items() if isinstance(hashes, Mapping) else hashes
        words = "; ".join(f"{run} {h if isinstance(h, str) else 'unknown'}" for run, h in pairs)
    return {"Software": "nutshake", "Scene": words}
