"""The element types offered, their quadrature, and the ones refused (they lock).

Measured here (stack-notes): linear tetrahedra are 14 % too stiff in tip deflection
even at 227k DOFs on the helicoid (volumetric and shear locking of a bending plate);
trilinear hexahedra lock in bending the same way. Quadratic elements converge.
"""

from __future__ import annotations

from dataclasses import dataclass

from skfem import ElementHex2, ElementHexS2, ElementTetP1, ElementTetP2

from .errors import FemError, out_of_range


@dataclass(frozen=True)
class ElementSpec:
    """A finite element choice: skfem element, mesh kind, quadrature order, export type."""

    name: str
    mesh_kind: str  # "hex" or "tet"
    intorder: int  # for the stiffness (exact on affine cells / full Gauss on hexes)
    inp_type: str  # CalculiX/Abaqus element written by fem.inp
    inp_nodes: int  # nodes per exported element

    def make(self):
        return {"HexS2": ElementHexS2, "Hex2": ElementHex2, "TetP2": ElementTetP2, STUDY_TETP1: ElementTetP1}[
            self.name
        ]()


ELEMENTS: dict[str, ElementSpec] = {
    # 3 x 3 x 3 Gauss on hexes (full integration, exact for the stiffness of a parallelepiped
    # of 20- and 27-node quadratic elements); degree 2 exact for P2 on straight tetrahedra.
    "HexS2": ElementSpec("HexS2", "hex", 4, "C3D20", 20),
    "Hex2": ElementSpec("Hex2", "hex", 4, "C3D20", 20),
    "TetP2": ElementSpec("TetP2", "tet", 2, "C3D10", 10),
}

REFUSED: dict[str, str] = {
    "TetP1": "linear tetrahedra lock in bending: tip deflection 14 % too stiff at 227k DOFs here",
    "Hex1": "trilinear hexahedra lock in bending (shear locking of a thin plate)",
}


#: Opt-in for the model-ladder study only (cases/report/study.py measures the locking): never offered
#: to a case, the CLI or the life loop, which keep refusing "TetP1".
STUDY_TETP1 = "TetP1:study-only"
STUDY_ONLY: dict[str, ElementSpec] = {STUDY_TETP1: ElementSpec(STUDY_TETP1, "tet", 2, "C3D4", 4)}


def element_spec(name: str) -> ElementSpec:
    """The :class:`ElementSpec` for ``name``; refuse locking and unknown elements."""
    if name in STUDY_ONLY:
        return STUDY_ONLY[name]
    if name in REFUSED:
        raise FemError(
            f"fem.element = {name!r}: refused, {REFUSED[name]}; allowed one of {', '.join(repr(k) for k in ELEMENTS)}"
        )
    if name not in ELEMENTS:
        raise out_of_range("fem.element", name, "one of " + ", ".join(repr(k) for k in ELEMENTS))
    return ELEMENTS[name]
