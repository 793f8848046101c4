"""bench/engine_log.py, the one reader of the engines' loop summaries that the bench scripts
share, on excerpts of a LIGGGHTS shake's log (a summary per period, then a settling check) and
of a LAMMPS log (no pair or neighbour lines in LIGGGHTS's form)."""

import pytest
from numpy.testing import assert_allclose

import engine_log  # noqa: E402

LIGGGHTS = """\
Setting up run ...
Loop time of 24.0 on 1 procs for 17088 steps with 6401 atoms, finish time Sun Dec 20 10:00:00 2026

Pair  time (%) = 13.0 (54.2)
Neigh time (%) = 7.0 (29.2)
Neighbor list builds = 450
Loop time of 8.125 on 1 procs for 5696 steps with 6401 atoms, finish time Sun Dec 20 10:00:08 2026

Pair  time (%) = 4.5 (55.4)
Neigh time (%) = 2.25 (27.7)
Comm  time (%) = 0.01 (0.1)
Neighbor list builds = 151
Dangerous builds = 0
Loop time of 7.875 on 1 procs for 5696 steps with 6400 atoms, finish time Sun Dec 20 10:00:16 2026

Pair  time (%) = 4.25 (54.0)
Neigh time (%) = 2.5 (31.7)
Neighbor list builds = 149
print           "NUTSHAKE shake done periods ${periods_done}"
NUTSHAKE shake done periods 5
Loop time of 0.5 on 1 procs for 1847 steps with 6400 atoms, finish time Sun Dec 20 10:00:17 2026

Pair  time (%) = 0.3 (60.0)
Neigh time (%) = 0.05 (10.0)
Neighbor list builds = 3
Loop time of 0.5 on 1 procs for 1847 steps with 6400 atoms, finish time Sun Dec 20 10:00:18 2026

Neighbor list builds = 2
"""

# A shake without the early stop: one run of every period, then the settling's checks, which
# repeat (the longest repeated step count is theirs, not the shake's).
ONE_RUN = """\
Loop time of 60.0 on 1 procs for 473760 steps with 401 atoms
Neighbor list builds = 9000
NUTSHAKE shake done periods 20
Loop time of 0.6 on 1 procs for 4618 steps with 401 atoms
Neighbor list builds = 40
Loop time of 0.6 on 1 procs for 4618 steps with 401 atoms
Neighbor list builds = 41
"""

LAMMPS = """\
Loop time of 2.5 on 2 procs for 1000 steps with 400 atoms

Performance: 1234.5 tau/day, 400.0 timesteps/s
MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
Pair    | 1.2        | 1.3        | 1.4        |   2.0 | 52.00
Total # of neighbors = 2000
Neighbor list builds = 12
Loop time of 0 on 2 procs for 0 steps with 400 atoms
"""


def test_every_loop_summary_is_read_with_its_pair_neighbour_and_builds():
    loops = engine_log.loops(LIGGGHTS)
    assert [x["steps"] for x in loops] == [17088, 5696, 5696, 1847, 1847]
    assert [x["atoms"] for x in loops] == [6401, 6401, 6400, 6400, 6400]
    assert_allclose([x["wall"] for x in loops], [24.0, 8.125, 7.875, 0.5, 0.5])
    assert_allclose([x["pair"] for x in loops[:4]], [13.0, 4.5, 4.25, 0.3])
    assert_allclose([x["neigh"] for x in loops[:4]], [7.0, 2.25, 2.5, 0.05])
    assert loops[4]["pair"] is None and loops[4]["neigh"] is None
    assert [x["builds"] for x in loops] == [450, 151, 149, 3, 2]


def test_the_shake_is_what_runs_before_its_end_not_the_settling_after_it(tmp_path):
    log = tmp_path / "liggghts.log"
    log.write_text(LIGGGHTS)
    shake = engine_log.shake_loops(log)
    assert [x["steps"] for x in shake] == [17088, 5696, 5696]
    assert [x["steps"] for x in engine_log.period_loops(log)] == [5696, 5696]
    ps, wall = engine_log.particle_steps(log, shake_only=True)
    assert ps == 17088 * 6401 + 5696 * 6401 + 5696 * 6400
    assert_allclose(wall, 40.0)
    ps_all, wall_all = engine_log.particle_steps(log)
    assert ps_all == ps + 2 * 1847 * 6400
    assert_allclose(wall_all, 41.0)


def test_a_shake_run_in_one_go_is_that_run_though_the_settling_checks_repeat():
    (shake,) = engine_log.shake_loops(ONE_RUN)
    assert shake["steps"] == 473760 and shake["builds"] == 9000
    assert engine_log.particle_steps(ONE_RUN, shake_only=True) == (473760 * 401, 60.0)
    with pytest.raises(ValueError, match="no repeated period loop"):
        engine_log.period_loops(ONE_RUN)


def test_a_lammps_log_has_no_pair_time_in_liggghts_form_and_a_single_run_is_the_shake():
    loops = engine_log.loops(LAMMPS)
    assert [x["procs"] for x in loops] == [2, 2]
    assert loops[0]["pair"] is None and loops[0]["builds"] == 12
    assert loops[1]["builds"] is None
    assert engine_log.shake_loops(LAMMPS) == [loops[0]]      # no marker: the whole log


def test_a_log_without_loops_is_a_clear_error(tmp_path):
    log = tmp_path / "empty.log"
    log.write_text("ERROR: Lost atoms\n")
    with pytest.raises(ValueError, match="no 'Loop time' line"):
        engine_log.shake_loops(log)
