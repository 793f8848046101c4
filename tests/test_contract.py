"""The scene contract, section by section; the floor law's one home; the markers' one home; the
workflow's helpers; atomic writes. No engine runs here (the golden decks and the engine tests
prove the decks still run)."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.io import markers
from nutshake.derive import scene as scene_mod
from nutshake.derive import contact as contact_mod
from nutshake.derive.config import ConfigError, deep_merge, resolve_config
from nutshake.io.files import atomic_path, atomic_write_json, format_duration
from nutshake.run.render import TEMPLATE_ROOT, render_deck, template_files
from nutshake.run.stages import PhysicsError, shake_report
from nutshake.derive.vibration import derive_vibration, displacement_range, wall_height
from nutshake.run.workflow import TRADEOFF_SETTINGS, load_experiments, tradeoff_runs


# --- the sections ----------------------------------------------------------------------------

def test_derive_scene_gives_the_hand_values(tiny_config):
    """The assembled scene against values computed here from the config: the floor's period
    and peak speed, the time step from the smallest grains' closed-form collision time, the
    steps and outputs a period, the type ids, and the settle budget after the shake."""
    cfg = resolve_config(tiny_config())
    s = scene_mod.derive_scene(cfg, resolved=True)
    vib, num = cfg["vibration"], cfg["numerics"]
    period = 2 * math.pi * math.sqrt(vib["amplitude"] / vib["gamma"])     # g = 1
    assert_allclose(s["vibration"]["period"], period, rtol=1e-12)
    assert_allclose(-s["vibration"]["velocity_amplitude"],
                    math.sqrt(vib["gamma"] * vib["amplitude"]), rtol=1e-12)
    # n size classes at the centres of n equal bins of d (1 -+ spread): the smallest is
    # d (1 - spread (1 - 1/n)).
    bed = cfg["bed"]
    rho = bed["density"]
    d_min = bed["grain_diameter"] * (1 - bed["size_spread"] * (1 - 1 / bed["size_classes"]))
    m = math.pi / 6 * rho * d_min ** 3 / 2          # two smallest grains' reduced mass
    con = cfg["contact"]
    c = con["gamma_n"] if con["damping"] == "absolute" else con["gamma_n"] * m
    w0 = math.sqrt(con["kn"] / m)
    zeta = c / (2 * math.sqrt(con["kn"] * m))
    smallest = [p for p in s["contact"]["pairs"] if p["name"] == "smallest grain-grain"][0]
    if not con["limit_force"]:
        assert_allclose(smallest["collision_time"], math.pi / (w0 * math.sqrt(1 - zeta ** 2)),
                        rtol=1e-9)
    assert_allclose(smallest["m_eff"], m, rtol=1e-9)
    assert_allclose(s["numerics"]["timestep"],
                    num["timestep_fraction"] * smallest["collision_time"], rtol=1e-12)
    # Whole steps an output and whole outputs a period, the step shortened to fit.
    outputs = round(1 / cfg["run"]["output_interval"])
    per_output = math.ceil(period / s["numerics"]["timestep"] / outputs)
    assert s["shake"]["steps_per_period"] == outputs * per_output
    assert_allclose(s["shake"]["timestep"], period / (outputs * per_output), rtol=1e-12)
    assert s["shake"]["steps"] == outputs * per_output * cfg["run"]["periods"]
    assert s["shake"]["settle_checks"] == s["relax"]["max_checks"]
    assert s["types"] == {"bed": 1, "large": 2, "wall": 3, "count": 3}


def test_bidisperse_grains_section(tiny_config):
    cfg = resolve_config(tiny_config(scene="bidisperse", bed={"grain_count": 120},
                                     large={"grain_diameter": 2.0, "grain_count": 12}))
    grains = scene_mod.derive_grains(cfg)
    assert grains["tracer"] is None and grains["large"]["grain_count"] == 12
    assert grains["large"]["size_ratio"] == pytest.approx(2.0)
    pack = scene_mod.derive_pack(cfg, grains, scene_mod.derive_box(
        cfg, derive_vibration(cfg["vibration"])), 1e-3)
    assert len(pack["large_region"]["atoms"]) == 12 and pack["expected_large"] == 12
    names = [p["name"] for p in scene_mod.derive_contact(cfg, grains)["pairs"]]
    assert "large-large" in names and "large-grain" in names


def test_box_envelope_widens_the_box_only_in_the_lab(tiny_config):
    cfg = resolve_config(tiny_config())
    v = derive_vibration(cfg["vibration"])
    own = scene_mod.derive_box(cfg, v)
    wide = scene_mod.derive_box(cfg, v, envelope=(-5.0, 3.0))
    assert wide["zlo"] == pytest.approx(-6.0)
    assert wide["zhi"] - own["zhi"] == pytest.approx(3.0 - max(v["displacement_max"], 0.0))
    still = derive_vibration({**cfg["vibration"], "frame": "comoving"})
    assert scene_mod.derive_box(cfg, still, envelope=(-5.0, 3.0))["zlo"] == -1.0


def test_pair_friction_rules():
    con = {"friction_grain_grain": 0.5, "friction_grain_wall": 0.9, "friction_rule": "pair"}
    assert contact_mod.pair_friction(con) == (0.5, 0.9)
    assert contact_mod.pair_friction({**con, "friction_rule": "materials_min"}) == (0.5, 0.5)


def test_contact_coefficients_from_restitution():
    con = {"specify": "restitution", "restitution": 0.9, "collision_time": 0.01,
           "limit_force": False, "damping": "absolute", "kt_over_kn": 0.5,
           "gammat_over_gamman": 0.5}
    m = 0.25
    kn, kt, gn, gt = contact_mod.contact_coefficients(con, m)
    # Closed form of the plain law: t_c = pi / sqrt(k/m - (c/2m)^2), e = exp(-c t_c / 2m).
    c = -2 * m * math.log(0.9) / 0.01
    assert gn == pytest.approx(c, rel=1e-9)
    assert kn == pytest.approx(m * ((math.pi / 0.01) ** 2 + (c / (2 * m)) ** 2), rel=1e-9)
    assert (kt, gt) == (pytest.approx(kn / 2), pytest.approx(gn / 2))


# --- the floor law ---------------------------------------------------------------------------

@pytest.mark.parametrize("law,phase", [("sine", 0.0), ("cosine", 0.0), ("cosine", 0.7)])
def test_floor_law_coefficients(law, phase):
    v = derive_vibration({"gamma": 3.0, "amplitude": 1.5, "frequency": None, "phase": phase,
                          "law": law, "frame": "lab"})
    t = np.linspace(0, 3 * v["period"], 301)
    direct = (1.5 * np.sin(v["omega"] * t) if law == "sine"
              else 1.5 * (np.cos(v["omega"] * t + phase) - math.cos(phase)))
    assert_allclose(wall_height(v, t), direct, atol=1e-12)
    assert wall_height(v, 0.0) == pytest.approx(0.0, abs=1e-12)
    lo, hi = displacement_range(v)
    assert lo == pytest.approx(direct.min(), abs=1e-3) and hi == pytest.approx(direct.max(),
                                                                                 abs=1e-3)
    # The floor's velocity: the derivative of the law, and the start velocity at t = 0.
    h = 1e-6
    slope = (wall_height(v, h) - wall_height(v, -h)) / (2 * h)
    assert v["start_velocity"] == pytest.approx(slope, rel=1e-6, abs=1e-9)
    assert v["velocity_amplitude"] * math.sin(v["cos_phase"]) == pytest.approx(slope, rel=1e-6,
                                                                                 abs=1e-9)
    assert v["gamma"] == pytest.approx(3.0)


def _floor_line(deck: str) -> str:
    return re.search(r"^variable\s+wall_z equal (.*)$", deck, re.M).group(1)


def _evaluate(expr: str, t: float) -> float:
    """The deck's equal-style expression at time t (step*dt = t)."""
    return eval(expr.replace("step*dt", repr(t)), {"cos": math.cos, "sin": math.sin})


@pytest.mark.parametrize("engine,frame,law,phase", [
    ("liggghts", "lab", "sine", 0.0), ("liggghts", "lab", "cosine", 0.4),
    ("liggghts", "comoving", "cosine", 0.4), ("lammps", "lab", "cosine", 0.0),
    ("lammps", "comoving", "sine", 0.0)])
def test_every_deck_prints_the_one_floor_law(tiny_scene, engine, frame, law, phase):
    s = tiny_scene(engine=engine, vibration={"frame": frame, "law": law, "phase": phase})
    deck = render_deck(engine, "shake", scene_mod.stage_view(s, "shake"), mesh_file="m.stl",
                       restart_in="in", series_out="s", final_dump="f", restart_out="o",
                       checkpoint="c.*", resume_step=None, snapshots="snap", es=None, sr=None)
    expr = _floor_line(deck)
    for t in (0.0, 0.3, 1.7, 2.9):
        assert _evaluate(expr, t) == pytest.approx(float(wall_height(s["vibration"], t)),
                                                   abs=1e-9)
    assert len(re.findall(r"^variable\s+wall_z", deck, re.M)) == 1


# --- the markers -----------------------------------------------------------------------------

def test_marker_prints_and_parses_its_own_line():
    line = markers.RELAX_FINAL.line(ke_per_mass=3.5e-05, threshold=1e-4)
    assert line == "NUTSHAKE relax final ke_per_mass 3.5e-05 threshold 0.0001"
    assert markers.RELAX_FINAL.print(ke_per_mass="${ke}", threshold=1e-4) == \
        'print           "NUTSHAKE relax final ke_per_mass ${ke} threshold 0.0001"'
    log = f"noise\n{line}\nNUTSHAKE relax final ke_per_mass 2e-05 threshold 0.0001\n"
    assert markers.RELAX_FINAL.last(log) == {"ke_per_mass": "2e-05", "threshold": "0.0001"}
    assert len(markers.RELAX_FINAL.find(log)) == 2
    with pytest.raises(KeyError, match="threshold"):
        markers.RELAX_FINAL.line(ke_per_mass=1.0)


def test_no_template_writes_a_marker_by_hand():
    """Every NUTSHAKE line of the decks comes from nutshake.io.markers."""
    for path in TEMPLATE_ROOT.rglob("*.j2"):
        assert not re.search(r'print\s+"NUTSHAKE', path.read_text()), path


def test_every_marker_a_deck_prints_is_checked(tiny_scene):
    """Each marker the rendered decks print is one the stages parse (markers.ALL)."""
    s = tiny_scene()
    printed = set()
    files = dict(mesh_file="m.stl", restart_in="in", restart_out="o", bed_dump="b",
                 series_out="s", final_dump="f", checkpoint="c.*", resume_step=None,
                 snapshots="snap", sr=None, data_file="d",
                 es={"first_check": 10, "n_checks": 2, "plan": "p", "verdict": "v"})
    for stage in ("pack", "relax", "shake"):
        deck = render_deck("liggghts", stage, s, **files)
        for line in re.findall(r'^print\s+"(NUTSHAKE .*)"$', deck, re.M):
            hits = [m for m in markers.ALL.values() if m.pattern.match(line)]
            assert hits, line
            printed |= {m.name for m in hits}
    assert printed >= {"pack_grains", "relax_check", "relax_final", "shake_stopped",
                       "shake_done", "settle_final"}


def _shake_log(scene, ke="5e-05", stopped=None, done=None):
    spp = scene["shake"]["steps_per_period"]
    end = stopped if stopped is not None else scene["shake"]["steps"]
    lines = []
    if stopped is not None:
        lines.append(markers.EARLY_STOP_CHECK.line(periods=end // spp, samples=3, streak=3,
                                                   stalled=1, escaped=0, stop=1))
        lines.append(markers.SHAKE_STOPPED.line(step=end))
    lines.append(markers.SHAKE_DONE.line(periods=done if done is not None else end // spp))
    lines.append(markers.SETTLE_FINAL.line(ke_per_mass=ke, threshold=1e-4))
    return "\n".join(lines) + "\n"


def test_shake_report_reads_and_checks_the_shake(tiny_scene):
    s = tiny_scene()
    spp = s["shake"]["steps_per_period"]
    full = shake_report(_shake_log(s), s)
    assert full["end_step"] == s["shake"]["steps"] and not full["stopped_early"]
    early = shake_report(_shake_log(s, stopped=2 * spp), s)
    assert early["end_step"] == 2 * spp and early["stalled"] and early["stopped_early"]
    with pytest.raises(PhysicsError, match="not at rest after the shake"):
        shake_report(_shake_log(s, ke="0.002"), s)
    with pytest.raises(PhysicsError, match="periods done"):
        shake_report(_shake_log(s, done=1), s)


# --- the workflow's helpers ------------------------------------------------------------------

def test_load_experiments_and_the_tradeoff_runs(root, raw_config):
    exps = load_experiments(raw_config("params"), [root / "config" / "params.yaml"],
                            root / "config" / "tradeoff.yaml")
    assert exps.main and exps.tradeoff and set(exps.all) == set(exps.main) | set(exps.tradeoff)
    name, exp = next(iter(exps.tradeoff.items()))
    rows = tradeoff_runs(exp, "res")
    assert len(rows) == len(exp.runs)
    row, run = rows[0], exp.runs[0]
    assert row["result"] == f"res/{name}/runs/{run.name}/post/segregation.csv"
    assert row["benchmarks"]["pack"] == f"res/{name}/beds/{run.bed}/pack/benchmark.tsv"
    assert set(row["settings"]) == set(TRADEOFF_SETTINGS)
    assert row["settings"]["setting_kn"] == run.scene["contact"]["kn"]


def test_load_experiments_refuses_a_clash_and_a_duplicate_key(tmp_path, raw_config, root):
    tradeoff = raw_config("tradeoff")
    name = next(iter(tradeoff["experiments"]))
    main = deep_merge(raw_config("params"), {"experiments": {name: {"sweep": {"seed": [7]}}}})
    with pytest.raises(ConfigError, match="defined both"):
        load_experiments(main, [], root / "config" / "tradeoff.yaml")
    dup = tmp_path / "dup.yaml"
    dup.write_text("name: a\nseed: 1\nseed: 2\n")
    with pytest.raises(ConfigError, match="seed"):
        load_experiments({"name": "a", "seed": 2}, [dup])


def test_template_files_follow_the_imports():
    names = {p.relative_to(TEMPLATE_ROOT).as_posix() for p in template_files("lammps", "shake")}
    assert names == {"lammps/shake.in.j2", "lammps/_common.j2", "common.j2", "sampling.j2"}
    names = {p.relative_to(TEMPLATE_ROOT).as_posix() for p in template_files("liggghts", "pack")}
    assert names == {"liggghts/pack.in.j2", "liggghts/_common.j2", "common.j2"}


# --- files -----------------------------------------------------------------------------------

def test_atomic_path_keeps_the_old_file_on_failure(tmp_path):
    out = tmp_path / "table.csv"
    out.write_text("old\n")
    with pytest.raises(RuntimeError):
        with atomic_path(out) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed")
    assert out.read_text() == "old\n" and not list(tmp_path.glob("*.part*"))
    with atomic_path(tmp_path / "fig.png", keep_suffix=True) as tmp:
        assert tmp.name == "fig.part.png"
        tmp.write_bytes(b"png")
    atomic_write_json(tmp_path / "a.json", {"b": 1, "a": 2})
    assert (tmp_path / "a.json").read_text() == '{\n "a": 2,\n "b": 1\n}\n'


def test_format_duration():
    assert [format_duration(s) for s in (None, 7, 245, 3723)] == ["-", "7s", "4m05s",
                                                                   "1h02m03s"]


def test_progress_line_past_the_planned_steps_says_settling():
    from nutshake.run.engine import Progress
    p = Progress(stage="shake", run="r", total_steps=1000, steps_per_period=100)
    p.step, p.updated, p.started = 500, 110.0, 100.0
    assert p.eta == pytest.approx(10.0) and "time left 10s" in p.line()
    p.step = 1200
    assert p.eta is None
    assert p.line() == "shake: the 1000 steps done, the bed settling (step 1200), elapsed 10s"


@pytest.mark.parametrize("key, value", [("rest_velocity", 0.2), ("surface_tolerance", 0.7),
                                        ("rest_dilation", 0.3), ("stay_fraction", 0.6),
                                        ("state_window", 16)])
def test_a_post_only_key_leaves_the_shake_alone_without_the_early_stop(tiny_config, key,
                                                                       value):
    """Without an early stop the shake deck reads no rule of the analysis (only the upper-layer
    window of its record): editing one re-runs post, not the shake. With the early stop, the
    rest and surface tests are the deck's own."""
    def views(early, escapes="stop"):
        run = {"early_stop_periods": early, "stall_stop_periods": None}
        base = scene_mod.derive_scene(tiny_config(run=run, checks={"escapes": escapes}))
        edited = scene_mod.derive_scene(tiny_config(run=run, checks={"escapes": escapes},
                                                    analysis={key: value}))
        return (scene_mod.stage_view(base, "shake") == scene_mod.stage_view(edited, "shake"),
                scene_mod.stage_view(base, "post") == scene_mod.stage_view(edited, "post"))
    assert views(None) == (True, False)
    assert views(3)[0] is (key not in scene_mod.SHAKE_ANALYSIS_KEYS)
    # Grains counted out each period (checks.escapes 'remove') run the same check.
    assert views(None, "remove")[0] is (key not in scene_mod.SHAKE_ANALYSIS_KEYS)


def test_progress_line_of_a_shake_that_may_stop_early_gives_a_bound():
    from nutshake.run.engine import Progress
    p = Progress(stage="shake", run="r", total_steps=1000, steps_per_period=100,
                 may_stop_early=True)
    p.step, p.updated, p.started = 500, 110.0, 100.0
    assert "time left at most 10s (the early stop may end it sooner)" in p.line()
