"""What the Snakemake rule files use, as plain tested functions: the experiments of the
configs (with the trade-off study's config laid beside the main one), the trade-off report's
inputs per run, and the logging of the thin scripts the rules call."""
from __future__ import annotations

import contextlib
import logging
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

from nutshake.derive.config import ConfigError, load_yaml, resolve_config, validate_resolved
from nutshake.derive.experiments import Experiment, expand
from nutshake.io import layout
from nutshake.io.readers import read_seed_counts


@dataclass
class Experiments:
    main: dict[str, Experiment]       # the config's experiments (target `all`)
    tradeoff: dict[str, Experiment]   # the trade-off study's (target `tradeoff`)

    @property
    def all(self) -> dict[str, Experiment]:
        return {**self.tradeoff, **self.main}


def load_experiments(config: Mapping, configfiles: Iterable[str | Path] = (),
                     tradeoff_config: str | Path | None = None,
                     results: str | Path = layout.RESULTS) -> Experiments:
    """The experiments of the workflow's config and of the trade-off study's own config.

    ``configfiles`` (the files Snakemake read ``config`` from, keeping the last of a key given
    twice) are read again with nutshake's loader, which refuses a duplicate key and names its
    line. The base scene is validated against the JSON schema as well. An experiment named in
    both configs must be the same experiment. With adaptive seeds (``seeds.min``), each
    setting runs the seeds its record under ``results`` holds (``nutshake seeds``). Raises
    :class:`ConfigError`."""
    for path in configfiles:
        load_yaml(path)
    validate_resolved(resolve_config({k: v for k, v in config.items() if k != "experiments"}))
    seeding = (config.get("seeds") or {}) if isinstance(config, Mapping) else {}
    try:
        counts = read_seed_counts(results) if seeding.get("min") is not None else None
    except ValueError as exc:
        raise ConfigError("seeds", str(results), str(exc)) from None
    main = expand(config, counts)
    tradeoff: dict[str, Experiment] = {}
    if tradeoff_config is not None and Path(tradeoff_config).exists():
        try:
            tradeoff = expand(load_yaml(tradeoff_config))
        except ConfigError as exc:
            raise ConfigError(exc.key, exc.value, f"{exc.reason} (in {tradeoff_config})") from None
    for name, exp in tradeoff.items():
        other = main.get(name)
        if other is not None and [(r.name, r.scene) for r in other.runs] != \
                [(r.name, r.scene) for r in exp.runs]:
            raise ConfigError(f"experiments.{name}", name,
                              f"the experiment is defined both by the config and by "
                              f"{tradeoff_config}, differently; rename one")
    return Experiments(main=main, tradeoff=tradeoff)


# The knobs of the trade-off study, as the report's columns: column -> (section, key) of the
# derived scene.
TRADEOFF_SETTINGS = {
    "setting_timestep": ("shake", "timestep"),
    "setting_dt_over_tc": ("numerics", "timestep_over_min_collision_time"),
    "setting_kn": ("contact", "kn"),
    "setting_walls": ("container", "walls"),
    "setting_mesh_segments": ("container", "mesh_segments"),
    "setting_diameter": ("container", "diameter"),
    "setting_grains": ("bed", "grain_count"),
    "setting_outputs_per_period": ("shake", "outputs_per_period"),
    "setting_skin": ("numerics", "skin"),
    "setting_shake_steps": ("shake", "steps"),
}


def tradeoff_runs(experiment: Experiment, results: str = "results") -> list[dict]:
    """What the trade-off report reads for each run of a trade-off experiment: its result,
    its series and bed, the progress and benchmark files of its three simulations, and the
    knobs' values."""
    out = []
    for r in experiment.runs:
        bed = layout.bed_dir(experiment.name, r.bed, results)
        run = layout.run_dir(experiment.name, r.name, results)
        stages = {"pack": bed, "relax": bed, "shake": run}
        out.append({
            "run": r.name, "variant": r.values["variant"], "seed": r.values.get("seed"),
            "scene": r.scene["scene"], "result": layout.join(run, layout.SEGREGATION),
            "series": layout.join(run, layout.SERIES), "bed": layout.join(bed, layout.BED_SUMMARY),
            "progress": {s: layout.stage_progress(d, s) for s, d in stages.items()},
            "benchmarks": {s: layout.stage_benchmark(d, s) for s, d in stages.items()},
            "settings": {col: r.scene[section][key]
                         for col, (section, key) in TRADEOFF_SETTINGS.items()},
        })
    return out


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
