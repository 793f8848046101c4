"""The lines the decks print for nutshake to read back: one home for their format and parsing.

A deck tells nutshake what happened by printing ``NUTSHAKE ...`` lines to the engine's log (the
grains a pack inserted, the kinetic energy at each relaxation check, where a shake stopped).
Each :class:`Marker` below is the one definition of such a line: the templates print it with
``{{ markers.NAME.print(...) }}`` and the stages parse it with :meth:`Marker.find`, so the two
cannot drift apart. Every marker printed is checked by a stage (see the ``checked by`` notes).
"""
from __future__ import annotations

import re
import string
from dataclasses import dataclass

from nutshake.io import layout


@dataclass(frozen=True)
class Marker:
    name: str
    text: str           # e.g. "NUTSHAKE relax check {check} ke_per_mass {ke_per_mass}"
    checked_by: str     # the function that reads it

    @property
    def fields(self) -> tuple[str, ...]:
        return tuple(f for _, f, _, _ in string.Formatter().parse(self.text) if f)

    def line(self, **values) -> str:
        """The marker's text with its fields filled (engine variables such as ``${n_bed}``, or
        numbers)."""
        missing = set(self.fields) - set(values)
        if missing:
            raise KeyError(f"marker {self.name} needs {', '.join(sorted(missing))}")
        return self.text.format(**{k: _text(v) for k, v in values.items()})

    def print(self, **values) -> str:
        """The deck command that prints the marker (LIGGGHTS and LAMMPS alike)."""
        return f'print           "{self.line(**values)}"'

    @property
    def pattern(self) -> re.Pattern:
        parts = []
        for literal, field, _, _ in string.Formatter().parse(self.text):
            parts.append(re.escape(literal))
            if field:
                parts.append(rf"(?P<{field}>\S+)")
        return re.compile("^" + "".join(parts) + r"\s*$", re.M)

    def find(self, log_text: str) -> list[dict[str, str]]:
        """Every occurrence in an engine log, in order, as {field: text}."""
        return [m.groupdict() for m in self.pattern.finditer(log_text)]

    def last(self, log_text: str) -> dict[str, str] | None:
        found = self.find(log_text)
        return found[-1] if found else None


def _text(value) -> str:
    if isinstance(value, bool):
        raise TypeError("a marker field is a number or an engine variable, not a boolean")
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)


PACK_GRAINS = Marker("pack_grains", "NUTSHAKE pack {family}_grains {count} expected {expected}",
                     "stages.pack")
RELAX_CHECK = Marker("relax_check", "NUTSHAKE relax check {check} ke_per_mass {ke_per_mass}",
                     "stages.relax")
RELAX_FINAL = Marker("relax_final",
                     "NUTSHAKE relax final ke_per_mass {ke_per_mass} threshold {threshold}",
                     "stages.relax")
EARLY_STOP_CHECK = Marker(
    "early_stop_check",
    "NUTSHAKE early_stop period {periods} rest_samples {samples} streak {streak} "
    "stalled {stalled} escaped {escaped} stop {stop}", "stages.shake")
EARLY_STOP_FAILED = Marker("early_stop_failed",
                           f"NUTSHAKE early_stop failed (see {layout.EARLY_STOP_LOG})",
                           "stages.shake")
SHAKE_STOPPED = Marker("shake_stopped", "NUTSHAKE shake stopped early at step {step}",
                       "stages.shake")
SHAKE_DONE = Marker("shake_done", "NUTSHAKE shake done periods {periods}", "stages.shake")
SETTLE_FINAL = Marker("settle_final",
                      "NUTSHAKE settle final ke_per_mass {ke_per_mass} threshold {threshold}",
                      "stages.shake")

ALL = {m.name: m for m in (PACK_GRAINS, RELAX_CHECK, RELAX_FINAL, EARLY_STOP_CHECK,
                           EARLY_STOP_FAILED, SHAKE_STOPPED, SHAKE_DONE, SETTLE_FINAL)}
