"""Sweeps from config: experiments expanded into runs, and runs grouped onto shared beds.

An experiment names overrides of the base scene (``set``) and lists to sweep (``sweep``, dotted
keys such as ``vibration.gamma``); every combination is a run. An experiment may also name
``variants``, settings that each change several keys at once (one knob of the trade-off study:
``dt_1_20: {numerics: {timestep_fraction: 0.05}}``); every variant is crossed with the sweep
and its name is the run's ``variant`` value. ``overrides`` set keys for some runs only: each
names the swept values it applies to (``when``, dotted keys of the sweep) and the keys it sets
(``set``), as in ``{when: {vibration.gamma: 9.0}, set: {vibration: {frame: lab}}}``; the runs
keep their names. Runs whose pack and relax stages
would be identical (a Gamma or amplitude sweep on one bed) share one settled bed, so that the
swept values start from the same grains, as in the reference study. The simulation box of a
shared bed is sized for the lowest and highest floor positions of every run of the experiment.

Names are readable: a run is named by its swept values (``tracer3_gamma2_seed1``), a bed by the
swept values that stay constant over the runs on it (``tracer3_seed1``, or ``base``).
"""
from __future__ import annotations

import contextlib
import copy
import itertools
import json
import re
from dataclasses import dataclass, field
from typing import Any, Mapping

from nutshake.derive.config import ConfigError, check_finite, deep_merge, resolve_config
from nutshake.derive.scene import derive_scene, stage_view
from nutshake.derive.vibration import derive_vibration, displacement_range
from nutshake.io import layout

SHORT = {
    "vibration.gamma": "gamma", "vibration.amplitude": "A", "vibration.frequency": "f",
    "vibration.phase": "phase", "tracer.diameter": "tracer", "large.grain_diameter": "large",
    "contact.friction_grain_grain": "mu_gg", "contact.friction_grain_wall": "mu_gw",
    "bed.grain_count": "n", "bed.size_spread": "spread", "container.diameter": "D",
    "container.width": "W", "container.shape": "", "tracer.density": "rho",
    "tracer.start": "start_", "bed.fill_height": "H",
    "seed": "seed",
}
GROUP_KEYS = ("tracer.diameter", "large.grain_diameter")


@dataclass
class Run:
    experiment: str
    name: str
    bed: str
    values: dict
    scene: dict


@dataclass
class Experiment:
    name: str
    description: str
    scene_kind: str
    swept: list
    runs: list = field(default_factory=list)
    beds: dict = field(default_factory=dict)     # bed name -> scene (pack/relax use it)
    reference: str | None = None                 # the reference variant of a trade-off study
    figure: str | None = None                    # a figure against a derived quantity

    @property
    def x_key(self) -> str | None:
        """The swept variable figures put on their x axis."""
        for k in self.swept:
            if k not in GROUP_KEYS and k not in ("seed", "variant"):
                return k
        return None

    @property
    def group_key(self) -> str | None:
        return next((k for k in self.swept if k in GROUP_KEYS), None)


def short_name(key: str) -> str:
    return SHORT.get(key, key.split(".")[-1])


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _set(cfg: dict, dotted: str, value: Any) -> None:
    parts = dotted.split(".")
    node = cfg
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ConfigError(dotted, value, f"'{p}' is not a section")
    node[parts[-1]] = value


def bed_key(scene: Mapping) -> str:
    """What a settled bed depends on: the pack and relax views of a scene, without names."""
    views = {st: {k: v for k, v in stage_view(scene, st).items() if k != "name"}
             for st in ("pack", "relax")}
    return json.dumps(views, sort_keys=True, default=str)


NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
NAME_LENGTH = 64          # experiment names (a folder under results/)
RUN_NAME_LENGTH = 120     # run names, made of the swept values (a folder too)
SPEC_KEYS = {"description", "set", "sweep", "variants", "reference", "figure", "overrides"}
FIGURES = ("aspect_ratio", "density_ratio")


def _check_specs(specs: Any, limits: Mapping) -> None:
    """The experiments' names and shapes, and the number of runs they make, before any run is
    resolved."""
    if not isinstance(specs, Mapping):
        raise ConfigError("experiments", specs, "experiments map a name to a sweep")
    total = 0
    for exp_name, spec in specs.items():
        key = f"experiments.{exp_name}"
        if not isinstance(exp_name, str) or not NAME.match(exp_name) or \
                len(exp_name) > NAME_LENGTH or exp_name.endswith("."):
            raise ConfigError(key, exp_name, f"an experiment name is a folder under results/: "
                              f"letters, digits, '_', '.', '-', starting with a letter or a "
                              f"digit, at most {NAME_LENGTH} characters")
        if exp_name == "collapse":
            raise ConfigError(key, exp_name, "results/collapse/ holds the collapse of the "
                              "config's `collapse` experiments: name the experiment otherwise")
        if not isinstance(spec, Mapping) or "sweep" not in spec:
            raise ConfigError(key, spec, "an experiment needs a 'sweep' mapping (it may be "
                              "empty)")
        extra = sorted(set(spec) - SPEC_KEYS)
        if extra:
            raise ConfigError(f"{key}.{extra[0]}", spec[extra[0]],
                              f"unknown key; allowed here: {', '.join(sorted(SPEC_KEYS))}")
        if spec.get("figure") is not None and spec["figure"] not in FIGURES:
            raise ConfigError(f"{key}.figure", spec["figure"],
                              f"one of {', '.join(FIGURES)}")
        sweep = spec.get("sweep") or {}
        if not isinstance(sweep, Mapping):
            raise ConfigError(f"{key}.sweep", sweep, "a sweep maps dotted keys to lists")
        count = 1
        for k, values in sweep.items():
            if not isinstance(values, list) or not values:
                raise ConfigError(f"{key}.sweep.{k}", values,
                                  "a sweep is a non-empty list of values")
            count *= len(values)
            seen: dict[str, Any] = {}
            for v in values:
                text = _fmt(v)
                if text in seen:
                    raise ConfigError(f"{key}.sweep.{k}", values,
                                      f"the values {seen[text]!r} and {v!r} give the same run "
                                      f"name '{short_name(k)}{text}' (so the same results "
                                      f"folder); make them distinct")
                seen[text] = v
        variants = spec.get("variants")
        count *= len(variants) if isinstance(variants, Mapping) and variants else 1
        total += count
        if total > limits["max_runs"]:
            raise ConfigError(f"{key}.sweep", f"{count} runs",
                              f"the experiments make more than limits.max_runs "
                              f"({limits['max_runs']}) runs; raise it on purpose")


@contextlib.contextmanager
def _run_context(experiment: str, run: str):
    """A config error raised for one run names the experiment and the run."""
    try:
        yield
    except ConfigError as exc:
        raise ConfigError(exc.key, exc.value,
                          f"{exc.reason} (experiment '{experiment}', run {run})") from None


def _sweep_of(exp_name: str, spec: Mapping) -> tuple[dict, Mapping | None, str | None]:
    """An experiment's sweep (its variants first, as the key ``variant``), variants and
    reference, checked."""
    sweep = dict(spec.get("sweep") or {})
    variants = spec.get("variants")
    if variants is not None:
        if not isinstance(variants, Mapping) or not variants or not all(
                isinstance(v, Mapping) or v is None for v in variants.values()):
            raise ConfigError(f"experiments.{exp_name}.variants", variants,
                              "variants map a name to the config keys it changes")
        sweep = {"variant": list(variants), **sweep}
    reference = spec.get("reference")
    if reference is not None and (variants is None or reference not in variants):
        raise ConfigError(f"experiments.{exp_name}.reference", reference,
                          "the reference must name one of the experiment's variants")
    return sweep, variants, reference


def _dotted(values: Mapping, prefix: str = "") -> list[str]:
    """The dotted paths of a nested mapping's leaves (and of its inner keys)."""
    out = []
    for k, v in values.items():
        path = f"{prefix}{k}"
        out.append(path)
        if isinstance(v, Mapping):
            out += _dotted(v, path + ".")
    return out


def _overrides_of(exp_name: str, spec: Mapping, sweep: Mapping) -> list[tuple[dict, dict]]:
    """An experiment's overrides, checked: (the swept values they apply to, the keys they
    set). A ``when`` names swept keys and values of their sweeps; one that no run matches is
    an error (a typo would otherwise change nothing)."""
    overrides = spec.get("overrides")
    if overrides is None:
        return []
    key = f"experiments.{exp_name}.overrides"
    if not isinstance(overrides, list):
        raise ConfigError(key, overrides, "overrides are a list of {when: ..., set: ...}")
    out = []
    for i, item in enumerate(overrides):
        where = f"{key}[{i}]"
        if not isinstance(item, Mapping) or set(item) != {"when", "set"}:
            raise ConfigError(where, item, "an override has exactly the keys 'when' (swept "
                              "values) and 'set' (the keys it sets)")
        when, values = item["when"], item["set"]
        if not isinstance(when, Mapping) or not when:
            raise ConfigError(f"{where}.when", when, "a mapping of swept keys to values")
        for k, v in when.items():
            if k not in sweep:
                raise ConfigError(f"{where}.when.{k}", v, "not a swept key of this experiment "
                                  f"(swept: {', '.join(sweep) or 'none'})")
            if _fmt(v) not in {_fmt(x) for x in sweep[k]}:
                raise ConfigError(f"{where}.when.{k}", v, f"not one of the swept values "
                                  f"{sweep[k]}: no run would take this override")
        if not isinstance(values, Mapping) or not values:
            raise ConfigError(f"{where}.set", values, "a mapping of the config keys to set")
        if "name" in values or "experiments" in values:
            raise ConfigError(f"{where}.set", values, "an override sets physical keys, not "
                              "the run's name or the experiments")
        swept = sorted(k for k in _dotted(values) if k in sweep)
        if swept:
            raise ConfigError(f"{where}.set.{swept[0]}", values, "a swept key: the run's "
                              "name says its swept value, so an override may not change it")
        out.append((dict(when), dict(values)))
    return out


def run_name_of(values: Mapping) -> str:
    """A run's name, made of its swept values (``tracer3_gamma2_seed1``; ``base`` for none)."""
    return "_".join(_fmt(v) if k == "variant" else f"{short_name(k)}{_fmt(v)}"
                    for k, v in values.items()) or "base"


def setting_of(run: Run) -> str:
    """The setting a run is a seed of: its name without the seed (``tracer3_gamma2``)."""
    return run_name_of({k: v for k, v in run.values.items() if k != "seed"})


def _resolve_runs(exp_name: str, start: Mapping, sweep: Mapping,
                  variants: Mapping | None,
                  overrides: list[tuple[dict, dict]] = (),
                  keep=None) -> list[tuple[str, dict, dict]]:
    """(name, swept values, resolved config) of every combination of the sweep (those ``keep``
    accepts, when given), with names that are distinct and usable as folders."""
    keys = list(sweep)
    combos = list(itertools.product(*(sweep[k] for k in keys))) or [()]
    resolved = []
    names: dict[str, dict] = {}
    for combo in combos:
        cfg = copy.deepcopy(start)
        values = dict(zip(keys, combo))
        if keep is not None and not keep(values):
            continue
        for k, v in values.items():
            if k == "variant":
                cfg = deep_merge(cfg, variants[v] or {})
            else:
                _set(cfg, k, v)
        for when, values_set in overrides:
            if all(_fmt(values[k]) == _fmt(v) for k, v in when.items()):
                cfg = deep_merge(cfg, values_set)
        run_name = run_name_of(values)
        if run_name in names:
            differ = next((k for k in keys if names[run_name][k] != values[k]
                           or type(names[run_name][k]) is not type(values[k])), None)
            raise ConfigError(f"experiments.{exp_name}.sweep"
                              + (f".{differ}" if differ else ""), run_name,
                              f"two runs would share the name '{run_name}' (and its "
                              f"results): {names[run_name]} and {values}; make the swept "
                              f"values distinct")
        names[run_name] = values
        if len(run_name) > RUN_NAME_LENGTH or not NAME.match(run_name):
            raise ConfigError(f"experiments.{exp_name}.sweep", run_name,
                              f"the run name made of the swept values is not a usable "
                              f"folder name (at most {RUN_NAME_LENGTH} characters of "
                              f"letters, digits, '_', '.', '-')")
        cfg["name"] = run_name
        with _run_context(exp_name, run_name):
            resolved.append((run_name, values, resolve_config(cfg)))
    return resolved


def _envelope(exp_name: str, resolved) -> tuple[float, float]:
    """The lowest and highest floor positions over an experiment's runs: one box for all, so
    that beds can be shared across amplitudes."""
    lows, highs = [], []
    for run_name, values, cfg in resolved:
        with _run_context(exp_name, run_name):
            lo, hi = displacement_range(derive_vibration(cfg["vibration"]))
        lows.append(lo)
        highs.append(hi)
    return min(lows), max(highs)


def _bed_names(groups: Mapping[str, list], scenes: Mapping, keys: list, n_runs: int,
               adaptive: bool) -> list[str]:
    """Each bed named by the swept values constant over its runs. With adaptive seeds a bed's
    runs grow as seeds are added, so its name is read off seed 1 (which every setting runs):
    the values constant over the settings that share the bed there, and its own seed; a bed
    keeps its name (and its folder) whatever seeds are added later."""
    def values(m):
        return scenes[m][0]
    if not adaptive:
        return ["_".join(_fmt(values(members[0])[k]) if k == "variant" else
                         f"{short_name(k)}{_fmt(values(members[0])[k])}" for k in keys
                         if len({_fmt(values(m)[k]) for m in members}) == 1
                         and len(members) < n_runs) or "base" for members in groups.values()]
    def setting(m):
        return run_name_of({k: v for k, v in values(m).items() if k != "seed"})
    at_seed1 = {}
    for members in groups.values():
        if values(members[0])["seed"] == 1:
            for m in members:
                at_seed1[setting(m)] = [values(o) for o in members]
    names = []
    for members in groups.values():
        first = values(members[0])
        like = at_seed1.get(setting(members[0]), [first])
        constant = [k for k in keys if k == "seed" or len({_fmt(v[k]) for v in like}) == 1]
        names.append("_".join(_fmt(first[k]) if k == "variant" else
                              f"{short_name(k)}{_fmt(first[k])}" for k in constant))
    return names


def _add_runs_on_beds(exp: Experiment, resolved, keys, envelope, adaptive: bool = False) -> None:
    """The experiment's runs, grouped onto the beds they share (identical pack and relax),
    each bed named by the swept values constant over its runs (:func:`_bed_names`)."""
    groups: dict[str, list] = {}
    scenes = {}
    for run_name, values, cfg in resolved:
        with _run_context(exp.name, run_name):
            scene = derive_scene(cfg, resolved=True, envelope=envelope)
        scenes[run_name] = (values, scene)
        groups.setdefault(bed_key(scene), []).append(run_name)
    for bed_name, members in zip(_bed_names(groups, scenes, keys, len(resolved), adaptive),
                                 groups.values()):
        if bed_name in exp.beds:      # two groups with the same constant values
            bed_name = f"{bed_name}_{len(exp.beds)}"
        bed_scene = copy.deepcopy(scenes[members[0]][1])
        bed_scene["name"] = bed_name
        exp.beds[bed_name] = bed_scene
        for m in members:
            exp.runs.append(Run(experiment=exp.name, name=m, bed=bed_name,
                                values=scenes[m][0], scene=scenes[m][1]))


def _check_rise_height(name: str, exp: Experiment) -> None:
    """The fixed-height rules can fire on every run: at rest the tracer's centre is at most
    about its radius above the settled surface (one grain diameter allowed for the estimate of
    the settled height, from the assumed packing)."""
    for run in exp.runs:
        s = run.scene
        rise = s["analysis"].get("rise_height") if s["scene"] == "tracer" else None
        if rise is None:
            continue
        height, radius = s["bed"]["height_estimate"], s["tracer"]["radius"]
        top = height + radius + s["bed"]["mean_diameter"]
        if rise > top:
            raise ConfigError("analysis.rise_height", rise,
                              f"run {name}/{run.name}: its settled bed is about {height:.1f} d "
                              f"deep, so a tracer resting at the surface has its centre near "
                              f"{height + radius:.1f} d and the fixed-height rules could never "
                              f"fire; set at most {top:.1f} d, or null to report neither")


def _check_targets(base: Mapping, out: Mapping[str, Experiment]) -> None:
    """The collapse and the derived figures name tracer experiments that can feed them."""
    for i, name in enumerate(base.get("collapse") or []):
        exp = out.get(name)
        if exp is None or exp.scene_kind != "tracer" or not (
                {"vibration.gamma", "vibration.amplitude", "vibration.frequency"} & set(exp.swept)):
            raise ConfigError(f"collapse[{i}]", name,
                              "the collapse puts tracer rise times against A omega and Gamma: "
                              "name tracer experiments of this config that sweep "
                              "vibration.gamma, amplitude or frequency")
    for name, exp in out.items():
        _check_rise_height(name, exp)
        if exp.figure and exp.scene_kind != "tracer":
            raise ConfigError(f"experiments.{name}.figure", exp.figure,
                              "the figure is of a tracer's rise: a tracer experiment only")


def _seed_filter(exp_name: str, sweep: Mapping, seeding: Mapping,
                 counts: Mapping[str, int] | None):
    """With adaptive seeds (config ``seeds.min``): the sweep with the seeds 1 ... max added, and
    the filter that keeps each setting's first ``counts[setting]`` seeds (``min`` for a
    setting not counted yet). An experiment sweeping ``seed`` itself keeps its own."""
    if seeding["min"] is None or "seed" in sweep:
        return sweep, None
    if seeding["min"] > seeding["max"]:
        raise ConfigError("seeds.min", seeding["min"],
                          f"more than seeds.max ({seeding['max']}): a setting runs at least "
                          f"min seeds and at most max")
    counts = dict(counts or {})

    def keep(values: Mapping) -> bool:
        setting = run_name_of({k: v for k, v in values.items() if k != "seed"})
        n = min(max(int(counts.get(setting, seeding["min"])), seeding["min"]), seeding["max"])
        return values["seed"] <= n
    return {**sweep, "seed": list(range(1, seeding["max"] + 1))}, keep


def expand(config: Mapping,
           seed_counts: Mapping[str, Mapping[str, int]] | None = None) -> dict[str, Experiment]:
    """Every experiment of a raw config with its runs and beds (derived scenes). With adaptive
    seeds (``seeds.min``), ``seed_counts`` (experiment -> setting -> seeds, the record
    ``nutshake seeds`` keeps) says how many seeds each setting has been given."""
    if not isinstance(config, Mapping):
        raise ConfigError("<root>", type(config).__name__, "a config is a mapping of keys")
    raw = copy.deepcopy(dict(config))
    specs = raw.pop("experiments", None) or {}
    base = resolve_config(raw)          # validates the base scene
    check_finite(specs, "experiments")
    _check_specs(specs, base["limits"])
    if not specs:
        specs = {base["name"]: {"description": "the configured scene", "sweep": {}}}
    out = {}
    for exp_name, spec in specs.items():
        sweep, variants, reference = _sweep_of(exp_name, spec)
        overrides = _overrides_of(exp_name, spec, sweep)
        sweep, keep = _seed_filter(exp_name, sweep, base["seeds"],
                                   (seed_counts or {}).get(exp_name))
        keys = list(sweep)
        resolved = _resolve_runs(exp_name, deep_merge(raw, spec.get("set") or {}), sweep,
                                 variants, overrides, keep)
        exp = Experiment(name=exp_name, description=spec.get("description", ""),
                         scene_kind=resolved[0][2]["scene"], swept=keys, reference=reference,
                         figure=spec.get("figure"))
        _add_runs_on_beds(exp, resolved, keys, _envelope(exp_name, resolved), keep is not None)
        order = {v: i for i, v in enumerate(variants or [])}
        exp.runs.sort(key=lambda r: [f"{order[r.values[k]]:06d}" if k == "variant" else
                                     str(type(r.values[k])) + _fmt(r.values[k]).zfill(12)
                                     for k in keys])
        out[exp_name] = exp
    _check_targets(base, out)
    return out


# Keys of a scene that name it or only describe it: two runs that differ in nothing else are
# the same simulation. ``friction_wall_material`` is the swept wall material under the study's
# friction rule (materials_min), whose grain-wall contacts take the smaller of it and the
# grains' friction: at 0.7 and 0.9 against grains of 0.5 every contact is the 0.5 run's.
# ``scene_hash`` (post's view) hashes every view with its name, so it names the run too.
_DESCRIPTIVE = ("name", "friction_wall_material", "scene_hash")


_NESTED = (dict, list, tuple, Mapping)


def _physics(view: Any) -> Any:
    # Only the nested values are walked (a view is a few hundred numbers in a few dozen
    # mappings: a sweep fingerprints every run while the workflow is parsed).
    if isinstance(view, Mapping):
        return {k: _physics(v) if isinstance(v, _NESTED) else v for k, v in view.items()
                if k not in _DESCRIPTIVE}
    if isinstance(view, (list, tuple)):
        return [_physics(v) if isinstance(v, _NESTED) else v for v in view]
    return view


def _bed_fingerprint(bed: Mapping) -> str:
    views = {"pack": stage_view(bed, "pack"), "relax": stage_view(bed, "relax")}
    return json.dumps(_physics(views), sort_keys=True, default=str)


def run_fingerprint(exp: Experiment, run: Run, beds: dict | None = None) -> str:
    """Everything the engine is given for a run, from the pack of its bed to its analysis:
    the stage views (every physical value a stage runs from) without names. ``beds``:
    the bed's part by (experiment, bed), reused across the runs that shake one bed."""
    beds = {} if beds is None else beds
    bed = beds.get((exp.name, run.bed))
    if bed is None:
        bed = beds[(exp.name, run.bed)] = _bed_fingerprint(exp.beds[run.bed])
    views = {"shake": stage_view(run.scene, "shake"),
             # Without the scene's hash, a name (descriptive): the same physics, the same key.
             "post": stage_view(run.scene, "post", with_hash=False)}
    return bed + json.dumps(_physics(views), sort_keys=True, default=str)


def same_runs(experiments: Mapping[str, Experiment]) -> dict[tuple[str, str], tuple[str, str]]:
    """Runs that are the very simulation of an earlier run (in the experiments' order), as
    (experiment, run) -> (experiment, run) of the one that is simulated. Under the study's
    friction rule the wall-friction sweep's 0.5, 0.7 and 0.9 are one simulation, the same as
    the Gamma sweep's Gamma 3 run on an identical bed: the pipeline shakes it once and every
    experiment's table and figures read it."""
    first: dict[str, tuple[str, str]] = {}
    same: dict[tuple[str, str], tuple[str, str]] = {}
    beds: dict = {}
    for exp in experiments.values():
        for run in exp.runs:
            key = run_fingerprint(exp, run, beds)
            if key in first:
                same[(exp.name, run.name)] = first[key]
            else:
                first[key] = (exp.name, run.name)
    return same


def simulated_as(exp: Experiment, run_name: str,
                 same: Mapping[tuple[str, str], tuple[str, str]]) -> tuple[str, str]:
    """The (experiment, run) whose directory holds a run: its own, or the earlier run it is
    the same simulation as (``same``, from :func:`same_runs`)."""
    return same.get((exp.name, run_name), (exp.name, run_name))


def run_files(root: Any, exp: Experiment, same: Mapping[tuple[str, str], tuple[str, str]],
              pattern: str) -> list[str]:
    """``pattern`` (a path under a run's directory, e.g. ``post/segregation.csv``) for every run
    of ``exp``, in its runs' order, under the results layout rooted at ``root``
    (``<root>/<experiment>/runs/<run>/<pattern>``): a run that is the same simulation as an
    earlier one (``same``) is read from that one's directory. The pipeline's input functions,
    ``bench/collect_study.py`` and ``bench/collapse_runs.py`` all find runs through it."""
    return [layout.join(layout.run_dir(e, r, root), pattern)
            for e, r in (simulated_as(exp, run.name, same) for run in exp.runs)]


def table_rows(exp: Experiment, same: Mapping[tuple[str, str], tuple[str, str]]) -> list[list]:
    """What an experiment's table needs of each run: [name, bed, swept values, the run it is
    simulated as ("experiment/run", or None when it is simulated in its own directory)]."""
    return [[r.name, r.bed, r.values,
             "/".join(same[(exp.name, r.name)]) if (exp.name, r.name) in same else None]
            for r in exp.runs]
