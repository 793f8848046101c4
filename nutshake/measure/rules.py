"""The segregation answers' rules, defined once: each rule's name, the columns of a result
row that carry it, and the words the tables, the CLI and the figures print for it."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable


@dataclass(frozen=True)
class AnswerRule:
    """One rule of a segregation answer: its name, the column saying whether the run got an
    answer by it, the column of the answer (periods), and its words (a table's heading, a
    figure's panel), its short name (a figure's legend), its label (a one-line summary) and its
    line style in a run's figure."""
    name: str
    answered: str
    measure: str
    words: str
    short: str
    label: str
    style: str


RISE_RULES = (
    AnswerRule("surface", "arrived_surface", "rise_time_surface_periods",
               "tracer's top within the tolerance of the free surface", "surface rule",
               "surface", "--"),
    AnswerRule("fixed_height", "reached_fixed_height", "rise_time_fixed_height_periods",
               "tracer's centre at the fixed height at the rest samples", "fixed height at rest",
               "fixed height", ":"),
    AnswerRule("study_rule", "reached_study_rule", "rise_time_study_rule_periods",
               "centre at the fixed height in the lab frame, any phase (the study's rule; not "
               "a time at rest)", "study's rule", "study's rule", "-."))
"""The tracer's three rise-time rules, side by side in every table and figure (docs/physics.md,
"Rise time, three rules side by side"): defined here once."""
CROSSING_RULE = AnswerRule("crossing", "crossed", "crossing_time_periods",
                           "the large family's centre of mass above the small one's",
                           "crossing", "crossing", "--")
"""The bidisperse bed's answer."""
RULES_BY_NAME = {r.name: r for r in RISE_RULES}
DEFINITIONS = {"tracer": [(r.answered, r.measure) for r in RISE_RULES],
               "bidisperse": [(CROSSING_RULE.answered, CROSSING_RULE.measure)]}
"""(answered column, measure column) of each rule, per scene."""


def is_tracer(columns: Iterable[str]) -> bool:
    """Whether a result table (or row) is a tracer's: it carries the surface rule's answer."""
    return RISE_RULES[0].measure in columns
