"""nutshake: a vibrated-bed DEM pipeline (pack, relax, shake, post) from one config file.

Commands take a config file where they need one (default: config/params.yaml)."""
from __future__ import annotations

import argparse
import json
import os
import socket
import sys
import time
from pathlib import Path

from nutshake.derive.config import ConfigError, iter_leaves, load_config, load_schema
from nutshake.io import layout
from nutshake.io.files import format_duration
from nutshake.run.render import STAGES, render_deck
from nutshake.derive.scene import derive_scene, stage_view

def _bar(fraction: float, width: int = 24) -> str:
    n = int(round(max(0.0, min(1.0, fraction)) * width))
    return "[" + "#" * n + "." * (width - n) + "]"


def _alive(pid) -> bool:
    if not pid:
        return False
    try:
        os.kill(int(pid), 0)
    except (OSError, ValueError):
        return False
    return True


def simulation_status(results: str | Path = "results") -> list[dict]:
    """One row per simulation stage found under ``results`` (its ``progress.json``)."""
    rows = []
    here = socket.gethostname()
    for progress in sorted(Path(results).glob(f"**/{layout.PROGRESS}")):
        try:
            p = json.loads(progress.read_text())
            if not isinstance(p, dict):
                raise ValueError(f"a {type(p).__name__}, not a record")
            float(p.get("updated") or 0)
        except (OSError, ValueError, TypeError) as exc:
            rows.append({"path": str(progress.parent), "stage": None, "status": "unreadable",
                         "fraction": 0.0, "periods": "-", "elapsed": None, "eta": None,
                         "message": f"{progress.name} unreadable ({exc}): the stage's own "
                                    f"{layout.RULE_LOG} says what it did"})
            continue
        status = p.get("status", "?")
        host = p.get("host")
        elsewhere = bool(host) and host != here
        if status == "running" and elsewhere:
            # A job on another host (a SLURM compute node seen from the login node): its pid
            # means nothing here; only its record's age tells.
            p["message"] = p.get("message") or f"running on {host}"
        elif status == "running" and not _alive(p.get("pid")):
            status = "failed"  # the process is gone without saying so: killed
            p["message"] = p.get("message") or "process no longer running (killed?)"
        if status == "running" and time.time() - float(p.get("updated") or 0) > 120:
            status = "stalled"
        total = p.get("total_steps") or 0
        step = p.get("step") or 0
        frac = 1.0 if status == "done" else (step / total if total else 0.0)
        spp = p.get("steps_per_period")
        rows.append({
            "path": str(progress.parent), "stage": p.get("stage"), "status": status,
            "fraction": frac,
            # The step counter goes on through the settling after the shake: cap it.
            "periods": (f"{min(step, total) / spp:.1f}/{total / spp:.0f}" if spp else "-"),
            "elapsed": p.get("elapsed"), "eta": p.get("eta") if status == "running" else None,
            "message": p.get("message", ""),
        })
    return rows


def cmd_status(args) -> int:
    rows = simulation_status(args.results)
    if not rows:
        print(f"no simulation under {args.results}/")
        return 0
    width = max(len(r["path"]) for r in rows)
    print(f"{'simulation':<{width}}  {'status':<8} {'progress':<26} {'periods':>9} "
          f"{'elapsed':>8} {'left':>8}")
    for r in rows:
        print(f"{r['path']:<{width}}  {r['status']:<8} {_bar(r['fraction'])} {r['periods']:>9} "
              f"{format_duration(r['elapsed']):>8} {format_duration(r['eta']):>8}")
        if r["status"] == "failed" and r["message"]:
            print(f"{'':<{width}}    {r['message'][:200]}")
    return 0


def _scene_of(args) -> dict:
    """The scene ``args.run`` (EXPERIMENT/RUN) of a config, or its base scene; every
    experiment is expanded first, so that a config the pipeline refuses is refused here too."""
    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand
    raw = load_yaml(args.config)
    experiments = expand(raw)
    if not args.run:
        base = dict(raw)
        base.pop("experiments", None)
        return derive_scene(base)
    exp, _, run = args.run.partition("/")
    if exp not in experiments:
        raise ConfigError("--run", args.run, f"no experiment '{exp}'; experiments: "
                          f"{', '.join(experiments)}")
    for r in experiments[exp].runs:
        if r.name == run:
            return r.scene
    raise ConfigError("--run", args.run, f"no run '{run}' in experiment '{exp}'; runs: "
                      f"{', '.join(r.name for r in experiments[exp].runs[:20])}")


def cmd_scene(args) -> int:
    print(json.dumps(_scene_of(args), indent=1))
    return 0


def cmd_render(args) -> int:
    from nutshake.run.stages import early_stop_plan, surface_plan
    scene = _scene_of(args)
    files = {"mesh_file": f"../{layout.CONTAINER_MESH}", "restart_in": "in.restart",
             "restart_out": "out.restart", "bed_dump": Path(layout.BED_DUMP).name,
             "series_out": Path(layout.SERIES).name, "final_dump": Path(layout.FINAL_DUMP).name,
             "mesh_dump": "mesh/container_*.stl", "checkpoint": layout.CHECKPOINT_GLOB,
             "resume_step": None, "snapshots": layout.SNAPSHOT_RECORD, "data_file": "cloud.data",
             # The settled bed is not known before relax: the preview prints 0 for the record's
             # window offset.
             "es": early_stop_plan(scene, None),
             "sr": surface_plan(scene, None, layout.SURFACE_RECORD)}
    sys.stdout.write(render_deck(scene["engine"], args.stage, stage_view(scene, args.stage),
                                 **files))
    return 0


def cmd_schema(args) -> int:
    for key, node in iter_leaves(load_schema()):
        print(f"{key:<34} default {json.dumps(node.get('default')):<10} "
              f"[{node.get('unit', '')}] {node.get('description', '').strip()}")
    return 0


def cmd_extremes(args) -> int:
    import tempfile
    from nutshake.studies.extremes import CASES, run_case, table
    rows = []
    with tempfile.TemporaryDirectory() as beds:     # one bed for the cases that only shake
        for name in CASES:
            with tempfile.TemporaryDirectory() as tmp:
                rows.append(run_case(name, tmp, beds=beds))
                print(f"{name}: {rows[-1]['outcome']}", file=sys.stderr)
    print(table(rows))
    return 0


def cmd_stop(args) -> int:
    """Ask a shake under way to stop at its next period check, keeping what it has."""
    from nutshake.run.stages import request_hand_stop
    try:
        path = request_hand_stop(args.run, args.reason)
    except ValueError as err:
        print(f"nutshake stop: {err}", file=sys.stderr)
        return 2
    print(f"{path}: the shake stops at its next check (the end of the period under way), "
          f"settles and writes its outputs as at an early stop; the pipeline then goes on, "
          f"and the run's result says it was stopped by hand at that period")
    return 0


def cmd_tables(args) -> int:
    """Every experiment's runs under ``results`` as markdown tables (rise or crossing times)."""
    from nutshake.measure.rules import RISE_RULES, is_tracer
    from nutshake.measure.tables import (markdown_table, partial_note, stale_notes, table_keys,
                                         tables_over_folders)
    found = False
    folders = args.results or [args.results_folder or "results"]
    current = _scene_hashes(args.config) if args.config else None
    # One table per experiment over every folder (batches of a study, other seeds).
    for name, (table, _) in tables_over_folders(folders).items():
        path = layout.experiment_table(name, Path())
        group, x = table_keys(table)
        # A table built from some of an experiment's runs (a seed run in part) says so.
        partial = [f"{folder}: {note} (its other runs not there; table.log names them)"
                   for folder in folders if (note := partial_note(Path(folder) / name))]
        if current is not None:
            partial += stale_notes(table, name, current, args.config)
        if is_tracer(table):
            for rule in RISE_RULES:
                if rule.answered not in table:     # a table analysed before the rule existed
                    continue
                definition, words = rule.name, rule.words
                print(f"\n### {path.parent.name}: rise time, {words}\n")
                print("".join(f"{line}\n\n" for line in partial), end="")
                print(markdown_table(table, x, group, definition))
        else:
            print(f"\n### {path.parent.name}\n")
            print("".join(f"{line}\n\n" for line in partial), end="")
            print(markdown_table(table, x, group))
        found = True
    if not found:
        print(f"no experiment tables under {', '.join(map(str, folders))}", file=sys.stderr)
        return 1
    return 0


def _scene_hashes(config: str) -> dict[str, dict[str, str]]:
    """experiment -> run -> the hash of the scene the config derives for it now."""
    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand
    from nutshake.derive.scene import scene_hash
    return {name: {r.name: scene_hash(r.scene) for r in exp.runs}
            for name, exp in expand(load_yaml(config)).items()}


def cmd_figures(args) -> int:
    """Every experiment's segregation-time figure over one or more results folders."""
    from nutshake.figures.experiment import segregation_time_over_folders
    stale = None
    if args.config:
        from nutshake.measure.tables import stale_notes
        current = _scene_hashes(args.config)

        def stale(table, name):
            notes = stale_notes(table, name, current, args.config)
            for note in notes:
                print(f"{name}: {note}", file=sys.stderr)
            return notes
    written = segregation_time_over_folders(args.results, args.out, stale)
    if not written:
        print(f"no experiment tables with a swept value under {', '.join(args.results)}",
              file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


def hours(h: float) -> str:
    """A duration in the unit a user reads: minutes below an hour, else hours."""
    if h < 1.0 / 60.0:
        return f"{3600 * h:.0f} s"
    return f"{60 * h:.0f} min" if h < 1.0 else f"{h:.1f} h"


def _workflow_root(command: str) -> Path | None:
    """The folder of the Snakefile: the checkout this package is in, else the current one;
    None (with a line saying what is needed) where there is none."""
    root = Path(__file__).resolve().parent.parent
    if not (root / "Snakefile").exists():
        # An installed package carries no workflow: the checkout's, where it is run from.
        root = Path.cwd()
        if not (root / "Snakefile").exists():
            print(f"nutshake {command}: no Snakefile here nor beside the installed package: run "
                  f"it from a clone of the nutshake repository (its Snakefile, rules/, "
                  f"templates/ and config/), or call snakemake there", file=sys.stderr)
            return None
    return root


def cmd_seeds(args) -> int:
    """Run a config's settings seed by seed until each answer's 95 % interval meets the
    config's seeds.target (nutshake.studies.seeds)."""
    import subprocess

    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand
    from nutshake.studies import seeds as seeded
    raw = load_yaml(args.config)
    seeding = _seeding_of(raw)
    if seeding["min"] is None:
        print(f"nutshake seeds: {args.config} sets no seeds.min, so its runs are the seeds its "
              f"experiments sweep: give seeds: {{min: 3, max: 10, target: 5.0}} (docs/config.md)",
              file=sys.stderr)
        return 2
    results = layout.RESULTS
    if args.report:
        added, cost, rows = _seeds_ahead(raw, seeding)
        print(seeded.round_table(rows))
        print(f"\nThe seeds these intervals ask for next: {added} run(s), about {cost:.2f} CPU h "
              f"(nutshake plan; the runs already finished count at their measured CPU time).")
        return 0
    root = _workflow_root("seeds")
    if root is None:
        return 2

    def run_round(experiments) -> int:
        targets = [layout.experiment_table(name, results) for name in experiments]
        cmd = [sys.executable, "-m", "snakemake", "-s", str(root / "Snakefile"), "-j",
               str(args.jobs), *targets, "--configfile", str(Path(args.config).resolve())]
        return subprocess.call(cmd)

    rows = seeded.run_rounds(lambda counts: expand(raw, counts), seeding, run_round, results,
                             rounds=args.rounds,
                             say=lambda line: print(line, file=sys.stderr))
    print(seeded.round_table(rows))
    return 0


def cmd_run(args, extra: list[str]) -> int:
    """Validate the config, then run the pipeline with Snakemake (extra arguments passed on)."""
    import subprocess

    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand
    experiments = expand(load_yaml(args.config))
    runs = sum(len(e.runs) for e in experiments.values())
    print(f"nutshake: {args.config}: {runs} run{'s' if runs != 1 else ''} in "
          f"{len(experiments)} experiment{'s' if len(experiments) != 1 else ''}; starting "
          f"snakemake -j{args.jobs}", file=sys.stderr)
    root = _workflow_root("run")
    if root is None:
        return 2
    cmd = [sys.executable, "-m", "snakemake", "-s", str(root / "Snakefile"), "-j",
           str(args.jobs), "--configfile", str(Path(args.config).resolve()), *extra]
    return subprocess.call(cmd)


def _refit_answers(tables, calibration: str) -> None:
    """``plan --calibrate-answers``: the answer time model refitted on measured runs, stored
    in the calibration file beside its rates, and checked on the runs marked for checking."""
    from nutshake.studies import answers
    from nutshake.studies import plan as planning
    measured_answers = answers.read_table(tables)
    model = answers.fit(measured_answers, planning.ANSWER_MODEL)
    stored = planning.load_calibration(calibration) or {}
    stored["answer_model"] = answers.to_calibration(model)
    Path(calibration).parent.mkdir(parents=True, exist_ok=True)
    Path(calibration).write_text(json.dumps(stored, indent=1) + "\n")
    checked = answers.check(model, measured_answers)
    print(f"answer time model fitted on {sum(measured_answers['role'] == 'fit')} runs "
          f"(written to {calibration}): tracer "
          + ", ".join(f"{k:g} d {v:.1f} T" for k, v in model["tracer"]["times"].items())
          + f", b = {model['tracer']['gamma_exponent']:.2f}; bidisperse "
          + ", ".join(f"{k:g} {v:.1f} T" for k, v in model["bidisperse"]["times"].items()))
    if len(checked):
        print(f"checked on {len(checked)} runs it was not fitted on: "
              + ", ".join(f"{r.run} {r.error:+.0%}" for r in checked.itertuples())
              + f"; on their total {answers.total_error(checked):+.0%}")


def _print_plan_rows(rows) -> None:
    print("| experiment | run | stage | grains | steps | periods | ranks | CPU h | "
          "CPU h, to the last period |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "periods" in r:
            periods = f"{r['periods']:.0f} of {r['of_periods']} ({r['basis']})"
        else:
            periods = "(measured)" if r["measured"] else ""
        print(f"| {r['experiment']} | {r['run']} | {r['stage']} | {r['grains']} | "
              f"{r['steps']:.3g} | {periods} | {r['ranks']} | {r['cpu_h']:.2f} | "
              f"{r['bound_cpu_h']:.2f} |")


def _print_against_plan(checked) -> None:
    """Finished shakes of a study under way against what the plan would have planned."""
    if not checked:
        return
    print("\nfinished shakes against the plan (as it would have planned them):\n")
    print("| experiment | run | periods | planned periods | CPU s | planned CPU s "
          "| planned CPU s for the periods run |")
    print("|---|---|---|---|---|---|---|")
    for r in checked:
        c = r["planned"]
        rate = (f"{3600 * c['cpu_h_for_periods']:.0f} "
                f"({c['cpu_h_for_periods'] / r['cpu_h'] - 1:+.0%})"
                if "cpu_h_for_periods" in c else "")
        print(f"| {r['experiment']} | {r['run']} | {r['periods']:.1f} | "
              f"{c['periods']:.0f} ({c['basis']}) | {3600 * r['cpu_h']:.0f} | "
              f"{3600 * c['cpu_h']:.0f} ({c['cpu_h'] / r['cpu_h'] - 1:+.0%}) | {rate} |")


def cmd_plan(args) -> int:
    """Steps and CPU hours of every simulation of a config, and the study's wall time."""
    import tempfile

    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand
    from nutshake.studies import plan as planning
    from nutshake.studies.calibration import calibrate
    raw = load_yaml(args.config)
    seeding = _seeding_of(raw)
    experiments = expand(raw, _seed_counts(seeding))
    if args.calibrate:
        with tempfile.TemporaryDirectory() as tmp:
            cal = calibrate(tmp, args.calibration)
        print(f"calibrated on this machine: {json.dumps(cal)} (written to {args.calibration})")
    if args.calibrate_answers:
        _refit_answers(args.calibrate_answers, args.calibration)
    calibration = planning.load_calibration(args.calibration)
    model = None
    if calibration and "answer_model" in calibration:
        from nutshake.studies import answers
        model = answers.from_calibration(calibration["answer_model"])
    table = planning.rates(calibration)
    result = planning.plan(experiments, table, args.results, model)
    n_runs = sum(len(e.runs) for e in experiments.values())
    n_same = sum(1 for r in result["rows"] if r.get("same_as"))
    n_beds = sum(1 for r in result["rows"] if r["stage"] == "relax")
    print(f"# plan for {args.config}: {n_runs} run{'s' if n_runs != 1 else ''}"
          + (f" ({n_runs - n_same} simulations: {n_same} are the same simulation as another "
             f"run, shaken once)" if n_same else "")
          + f" on {n_beds} bed{'s' if n_beds != 1 else ''}; throughput "
          + (f"calibrated on this machine ({args.calibration})" if calibration else
             "as measured on this project machine (nutshake/studies/data/calibration.yaml)")
          + ("; answer times refitted (" + str(args.calibration) + ")" if model else "")
          + (f"; finished simulations as measured in {args.results}" if args.results else ""))
    if not args.quiet:
        _print_plan_rows(result["rows"])
    ranks = max(int(e.runs[0].scene["numerics"]["mpi_ranks"]) for e in experiments.values())
    shakes = [r for r in result["rows"] if r["stage"] == "shake" and not r["measured"]
              and not r.get("same_as")]
    modelled = sum(1 for r in shakes if not r["basis"].startswith(("all", "stall test")))
    stalls = sum(1 for r in shakes if r["basis"].startswith("stall test"))
    print(f"\ntotal CPU, as expected: {hours(result['cpu_h'])} (shakes "
          f"{hours(result['shake_cpu_h'])}: {modelled} stopped early, at the rise or crossing "
          f"time expected from the runs measured so far, {stalls} at Gamma <= 1 where the "
          f"bed cannot lift, {len(shakes) - modelled - stalls} to their last period)")
    if modelled:
        slow = planning.plan(experiments, table, args.results, planning.scaled_model(1.5, model))
        print(f"if every modelled answer came 1.5 times later: {hours(slow['cpu_h'])} CPU, "
              f"{hours(planning.wall_hours(slow, 2, ranks))} with -j2 here")
    print(f"total CPU, every shake to its last period: {hours(result['bound_cpu_h'])} (the "
          f"bound)")
    if args.results:
        print(f"of which finished, as measured: {hours(result['measured_cpu_h'])}; the wall "
              f"times below are for what is left")
        _print_against_plan([r for r in result["rows"] if r.get("planned")])
    for cores in sorted({1, 2, args.cores}):
        print(f"wall time with snakemake -j{cores} here: "
              f"{hours(planning.wall_hours(result, cores, ranks))} as expected, "
              f"{hours(planning.wall_hours(result, cores, ranks, bound=True))} at most")
    print(f"wall time with the SLURM profile (200 jobs at once, no queue wait): "
          f"{hours(planning.cluster_hours(result))} as expected, "
          f"{hours(planning.cluster_hours(result, bound=True))} at most")
    if seeding["min"] is not None:
        added, cost, _ = _seeds_ahead(raw, seeding)
        print(f"seeds: {seeding['min']} to {seeding['max']} a setting, to a 95 % interval of "
              f"{seeding['target']:g} {seeding['target_unit']}; this plan counts the seeds given "
              f"so far ({layout.RESULTS}/<experiment>/{layout.SEED_RECORD}); the spreads "
              f"measured so far ask for {added} run(s) more, about {cost:.2f} CPU h "
              f"(`nutshake seeds {args.config} --report` names them)")
    return 0


def _seeding_of(raw) -> dict:
    """A raw config's ``seeds`` section, resolved."""
    from nutshake.derive.config import resolve_config
    return resolve_config({k: v for k, v in raw.items() if k != "experiments"})["seeds"]


def _seed_counts(seeding) -> dict | None:
    """The seeds given so far, where the config seeds adaptively."""
    from nutshake.io.readers import read_seed_counts
    return read_seed_counts(layout.RESULTS) if seeding["min"] is not None else None


def _seeds_ahead(raw, seeding) -> tuple[int, float, list[dict]]:
    """The rounds' next step from the results so far: the runs the intervals ask for, their
    CPU hours (the plan; finished runs at their measured CPU) and each setting's row."""
    from nutshake.derive.experiments import expand
    from nutshake.studies import plan as planning
    from nutshake.studies import seeds as seeded
    counts = _seed_counts(seeding) or {}
    now = expand(raw, counts)
    wanted, rows = {}, []
    for name, exp in now.items():
        wanted[name], exp_rows = seeded.decide(exp, seeded.read_table(layout.RESULTS, name),
                                               seeding, counts.get(name, {}))
        rows += exp_rows
    after = expand(raw, wanted)
    added = sum(len(e.runs) for e in after.values()) - sum(len(e.runs) for e in now.values())
    cost = (planning.plan(after, results=layout.RESULTS)["cpu_h"]
            - planning.plan(now, results=layout.RESULTS)["cpu_h"])
    return added, cost, rows


def cmd_twobody(args) -> int:
    import tempfile
    from nutshake.studies.twobody import PAIRS, measure
    scene = derive_scene(load_config(args.config))
    print("| pair | damping | restitution predicted | measured | collision time predicted | "
          "measured |\n|---|---|---|---|---|---|")
    for pair in PAIRS:
        with tempfile.TemporaryDirectory() as tmp:
            m = measure(scene, pair, tmp)
        print(f"| {pair} | {m['damping']} | {m['predicted_restitution']:.5f} | "
              f"{m['restitution']:.5f} ({100 * m['restitution_error']:+.2f} %) | "
              f"{m['predicted_collision_time']:.5g} | {m['collision_time']:.5g} "
              f"({100 * m['collision_time_error']:+.2f} %) |")
    return 0


CONFIG_HELP = "the config file (default: config/params.yaml)"


def _dispatch(args, extra) -> int:
    """Run the chosen command; a bad config or a closed pipe ends it with a line, not a trace."""
    try:
        if args.command == "run":
            return cmd_run(args, extra)
        return args.func(args)
    except ConfigError as exc:
        if exc.key == "<file>":     # the file itself: no such file, not UTF-8, not YAML
            print(f"nutshake: {exc.reason}: {exc.value}", file=sys.stderr)
        else:
            print(f"nutshake: invalid config: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:       # Ctrl-C: a line, not a traceback
        print("nutshake: interrupted. Finished stages are kept; an interrupted shake resumes "
              "from its last checkpoint when the same command runs again (add --unlock first "
              "if Snakemake says the folder is locked: docs/reliability.md).", file=sys.stderr)
        return 130
    except BrokenPipeError:         # `nutshake status | head`
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0


def _study_commands(command) -> None:
    """The commands that read or plan whole studies: tables, figures, plan, twobody."""
    p = command("tables", "print every experiment's rise or crossing times as markdown",
                cmd_tables)
    p.add_argument("results_folder", nargs="?", help=argparse.SUPPRESS)   # the old positional form
    p.add_argument("--results", nargs="+", default=None,
                   help="results folders (default: results); an experiment's tables in "
                        "several folders (batches, seeds) are read as one")
    p.add_argument("--config", default=None,
                   help="mark the rows made from a scene other than the one this config "
                        "derives now (their scene_hash)")
    p = command("figures", "draw every experiment's rise or crossing time against its swept "
                "value over several results folders (seeds: the answer, its 95 %% interval "
                "and every run)", cmd_figures)
    p.add_argument("--results", nargs="+", required=True,
                   help="results folders; an experiment's tables in several are read as one")
    p.add_argument("--out", required=True, help="folder of the figures (written if missing)")
    p.add_argument("--config", default=None,
                   help="mark, in a figure's title, the runs made from a scene other than the "
                        "one this config derives now (their scene_hash)")
    p = command("plan", "print the steps, CPU time and wall time of a config's runs, before "
                "anything runs", cmd_plan, config=True)
    p.add_argument("-j", "--cores", type=int, default=2, help="cores of snakemake -j here")
    p.add_argument("--calibrate", action="store_true",
                   help="measure this machine's throughput first (runs LIGGGHTS, about a minute)")
    p.add_argument("--calibration", default=layout.CALIBRATION,
                   help="this machine's measured throughput (default: %(default)s)")
    p.add_argument("--calibrate-answers", nargs="+", default=None, metavar="TABLE",
                   help="refit the answer time model on measured runs first (CSV tables with "
                        "a role column, 'fit' or 'check': nutshake.studies.answers) and store "
                        "it in the calibration file")
    p.add_argument("--quiet", action="store_true", help="totals only")
    p.add_argument("--results", default=None,
                   help="the results folder of this config's study under way: finished "
                        "simulations count at their measured CPU time")
    command("twobody", "measure one collision per pair type in the engine against the derived "
            "restitution and collision time (runs the engine, seconds)", cmd_twobody,
            config=True)


def main(argv=None) -> int:
    from nutshake import __version__
    parser = argparse.ArgumentParser(prog="nutshake", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-V", "--version", action="version", version=f"nutshake {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name, help_, func, config=False):
        words = help_.replace("%%", "%")        # argparse formats help, not descriptions
        p = sub.add_parser(name, help=help_, description=words[0].upper() + words[1:] + ".")
        if config:
            p.add_argument("config", nargs="?", default="config/params.yaml", help=CONFIG_HELP)
        p.set_defaults(func=func)
        return p

    p = command("run", "validate a config, then run the pipeline with Snakemake "
                "(further arguments go to Snakemake)", cmd_run, config=True)
    p.add_argument("-j", "--jobs", type=int, default=2, help="jobs at once (default: 2)")
    p = command("seeds", "run a config's settings seed by seed until each answer's 95 %% "
                "interval meets its seeds.target (resumes where it stopped)", cmd_seeds,
                config=True)
    p.add_argument("-j", "--jobs", type=int, default=2, help="jobs at once (default: 2)")
    p.add_argument("--rounds", type=int, default=20, help="most rounds (default: 20)")
    p.add_argument("--report", action="store_true",
                   help="print each setting's interval and decision from the results so far; "
                        "run nothing, record nothing")
    p = command("status", "list every simulation under results/ with its progress", cmd_status)
    p.add_argument("--results", default="results", help="the results folder (default: results)")
    p = command("stop", "stop a shake under way at its next period, keeping its outputs",
                cmd_stop)
    p.add_argument("run", help="results/<experiment>/runs/<run>, or its shake/ folder")
    p.add_argument("--reason", required=True, help="why (written into the run's result)")
    p = command("scene", "print the derived scene of a config as JSON", cmd_scene, config=True)
    p.add_argument("--run", help="EXPERIMENT/RUN: that run's scene (default: the base scene)")
    p = sub.add_parser("render", help="print one stage's deck for a config",
                       description="Print one stage's deck for a config, as it would run.")
    p.add_argument("stage", choices=STAGES, help="the stage")
    p.add_argument("config", nargs="?", default="config/params.yaml", help=CONFIG_HELP)
    p.add_argument("--run", help="EXPERIMENT/RUN: that run's deck (default: the base scene)")
    p.set_defaults(func=cmd_render)
    command("schema", "list every config key with its default, unit and meaning", cmd_schema)
    command("extremes", "run the engine on the stability matrix of small scenes and print its "
            "table (runs LIGGGHTS, about 15 minutes on 2 cores)", cmd_extremes)
    _study_commands(command)
    if not (sys.argv[1:] if argv is None else argv):
        parser.print_help()            # `nutshake` alone: the commands, not an error
        return 0
    args, extra = parser.parse_known_args(argv)
    if extra and args.command != "run":
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    return _dispatch(args, extra)


if __name__ == "__main__":
    sys.exit(main())
