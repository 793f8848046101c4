"""Helpers for the thin scripts that Snakemake rules call."""
from __future__ import annotations

import contextlib
import logging
import sys


@contextlib.contextmanager
def rule_logging(log_file: str, terminal=None):
    """Send the package's logging to the rule's log file; log any exception before it leaves.
    The simulations' progress lines (logger ``nutshake.progress``: start, every 30 s, end) go to
    the terminal as well (the job's stderr, which Snakemake shows), so a pipeline run is never
    a blind wait."""
    handler = logging.FileHandler(log_file, mode="w")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s",
                                           "%Y-%m-%d %H:%M:%S"))
    root = logging.getLogger()
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    live = logging.StreamHandler(terminal or sys.stderr)
    live.setFormatter(logging.Formatter("[%(asctime)s] %(message)s", "%H:%M:%S"))
    progress = logging.getLogger("nutshake.progress")
    progress.addHandler(live)
    try:
        yield logging.getLogger("nutshake")
    except Exception as exc:
        logging.getLogger("nutshake").error("%s: %s", type(exc).__name__, exc)
        print(f"nutshake: {type(exc).__name__}: {exc}", file=sys.stderr)
        raise
    finally:
        progress.removeHandler(live)
        root.removeHandler(handler)
        handler.close()
