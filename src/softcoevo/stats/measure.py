"""What a study's fitness measures (``physics.reading``), as its statistics and figures name and show it.

The paper's fitness is the free-end corner's rise after 0.07 s (``corner_rise``); the bending task reads the
free-end slab at rest (``end_rise``, ``tip_angle``; docs/bend.md). The statistics read the study's own reading
wherever they read "the fitness" (the robustness tables and claims among them), and the paper's 0.1-voxel
threshold applies only to the paper's reading. One :class:`Measure` per study, from its config, says which.
Its display keeps the paper's published axes (metres) and shows the other readings in millimetres or degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from softcoevo.physics.readings import READINGS, UNITS

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig

DESCRIPTIONS: dict[str, str] = {
    "corner_rise": "free-end corner z rise",
    "end_rise": "free-end slab's centroid rise",
    "tip_angle": "free-end slab's rotation about y",
}
"""What each reading of ``softcoevo.physics.readings`` measures, in a few words."""

DISPLAY: dict[str, tuple[str, float]] = {"m": ("mm", 1e3), "rad": ("°", 180.0 / math.pi)}
"""A reading's unit -> the unit it is shown in (figures, the viewer) and the factor to it."""


@dataclass(frozen=True)
class Measure:
    """The reading a study selects on, and whether it is read at rest (a rest rule: held actuation)."""

    name: str = "corner_rise"
    at_rest: bool = False

    def __post_init__(self) -> None:
        if self.name not in READINGS:
            raise ValueError(f"physics.reading: unknown reading {self.name!r}; allowed values: {', '.join(READINGS)}")

    @property
    def is_paper(self) -> bool:
        """The paper's reading (the corner after the run, no rest rule): the threshold applies, outputs as published."""
        return self.name == "corner_rise" and not self.at_rest

    @property
    def unit(self) -> str:
        """The unit of the recorded values (``m`` or ``rad``)."""
        return UNITS[self.name]

    @property
    def describe(self) -> str:
        """The reading in words, with "at rest" where the study reads it so."""
        return f"{self.name} ({DESCRIPTIONS[self.name]}{', at rest' if self.at_rest else ''})"

    @property
    def display(self) -> tuple[str, float]:
        """(unit, factor) the values are shown in: the paper's metres unchanged, else millimetres or degrees."""
        return (self.unit, 1.0) if self.is_paper else DISPLAY[self.unit]


PAPER = Measure()
"""The paper's reading."""


def measure_of(config: StudyConfig) -> Measure:
    """The study's measure from its ``physics`` section (softcoevo.physics.presets.reading_from_config)."""
    from softcoevo.physics.presets import reading_from_config

    reading = reading_from_config(config.section("physics") or {})
    return Measure(name=reading.name, at_rest=reading.rest_speed is not None)


def threshold_not_applicable(measure: Measure) -> str:
    """Why the paper's threshold claims do not apply to a study with another reading; empty where they do."""
    if measure.is_paper:
        return ""
    return (f"the 0.1-voxel threshold is the paper's corner rise after 0.07 s; this study reads {measure.name}"
            f"{' at rest' if measure.at_rest else ''} (docs/bend.md)")
