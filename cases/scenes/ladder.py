"""The ladder of structural models, cheapest first: its rungs (a model, an element and a
cross-section mesh) and the levels they are refined through.

``cases.scenes.selection`` walks it to the cheapest rung meeting an accuracy target (``LADDER``
for the helical-periodic sector, ``TURN_LEVELS`` for the open and full turns), and the ladder
study (``cases.report.study``) measures every rung against a converged reference.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..input.loader import Case
from .models import ModelChoice, sector_elements

#: Cross-section levels, coarse to fine: (radial elements, element layers through the thickness).
LEVELS: tuple[tuple[int, int], ...] = ((5, 1), (10, 2), (20, 4), (40, 8), (80, 16))

#: Element names in the study; TetP1 is run through fem's study-only entry (it locks).
ELEMENT_NAMES = ("HexS2", "Hex2", "TetP2", "TetP1")


@dataclass(frozen=True)
class Rung:
    """One point of the ladder."""

    model: str  # "plate", "sector", "turn" or "turns"
    element: str = "HexS2"  # one of ELEMENT_NAMES ("" for the plate)
    radial_elements: int = 10
    thickness_layers: int = 2
    turns: int = 1

    @property
    def mesh(self) -> str:
        return "" if self.model == "plate" else f"{self.radial_elements}x{self.thickness_layers}"

    @property
    def model_label(self) -> str:
        return f"turns:{self.turns}" if self.model == "turns" else self.model

    @property
    def label(self) -> str:
        if self.model == "plate":
            return "plate"
        return f"{self.model_label} {self.element} {self.mesh}"

    def finer(self) -> Rung:
        """The same model on the mesh refined by 2 (h/2) radially and through the thickness."""
        return replace(self, radial_elements=2 * self.radial_elements, thickness_layers=2 * self.thickness_layers)

    def as_sector(self) -> Rung:
        return replace(self, model="sector", turns=1)

    def choice(self, case: Case) -> ModelChoice:
        """The ``ModelChoice`` of this rung for ``case`` (grading and sector angle from the case)."""
        from fem.elements import STUDY_TETP1

        element = STUDY_TETP1 if self.element == "TetP1" else (self.element or "HexS2")
        if self.model == "plate":
            return ModelChoice(name="plate", element=element)
        g = case["mesh.radial_grading"] ** (10.0 / self.radial_elements)
        return ModelChoice(
            name=self.model,
            element=element,
            turns=self.turns,
            sector_deg=case["fem.sector_deg"],
            radial_elements=self.radial_elements,
            thickness_layers=self.thickness_layers,
            radial_grading=g,
            circumferential_elements=sector_elements(case) if self.model == "sector" else None,
        )


def rung_of(choice: ModelChoice) -> Rung:
    """The rung of a ``ModelChoice`` (inverse of :meth:`Rung.choice`, up to the grading)."""
    from fem.elements import STUDY_TETP1

    element = "TetP1" if choice.element == STUDY_TETP1 else choice.element
    if choice.name == "plate":
        return Rung("plate", "")
    return Rung(
        choice.name,
        element,
        choice.radial_elements,
        choice.thickness_layers,
        choice.turns if choice.name == "turns" else 1,
    )


#: The sector ladder, cheapest first: the Pareto front of the ladder study (docs/study.md,
#: bench/bench_study.py). TetP2 on the split-hex mesh was the cheapest element at every
#: accuracy on this flight (fewer quadrature points than the 27-point hexahedra).
LADDER: tuple[Rung, ...] = (
    Rung("sector", "TetP2", 5, 1),
    Rung("sector", "TetP2", 10, 2),
    Rung("sector", "TetP2", 20, 4),
    Rung("sector", "TetP2", 40, 8),
)
#: Open-turn and full-turn ladders (their cross-sections; circumferential 3 degrees per element).
TURN_LEVELS = ((5, 1), (10, 2), (20, 4))
