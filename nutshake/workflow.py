"""Helpers for the thin scripts that Snakemake rules call."""
from __future__ import annotations

import contextlib
import logging
import sys


@contextlib.contextmanager
def rule_logging(log_file: str):
    """Send the package's logging to the rule's log file; log any exception before it leaves."""
    handler = logging.FileHandler(log_file, mode="w")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s",
                                           "%Y-%m-%d %H:%M:%S"))
    root = logging.getLogger()
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    try:
        yield logging.getLogger("nutshake")
    except Exception as exc:
        logging.getLogger("nutshake").error("%s: %s", type(exc).__name__, exc)
        print(f"nutshake: {type(exc).__name__}: {exc}", file=sys.stderr)
        raise
    finally:
        root.removeHandler(handler)
        handler.close()
