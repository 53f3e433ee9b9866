"""Scenes: case files, their schema and validation, and the commands that run them.

``cases`` is the top of the import graph: it wires ``wear`` (physics), ``mesh``
(geometry) and ``fem`` (elasticity) together. Nothing below imports it.
"""

from .errors import CaseError
from .loader import Case, DutyPoint, load_case

__all__ = ["Case", "CaseError", "DutyPoint", "load_case"]
