"""Linear elasticity with scikit-fem on a given flight mesh and given loads.

Public API::

    fem.solve(flight_mesh, material, loads, ends="helical", element="HexS2", solver="auto",
              recover="all") -> StressResult
    fem.Material(youngs_modulus_pa, poisson_ratio, density_kg_per_m3)
    fem.Loads(traction=None, uniform_pressure_pa=None, angular_speed_rad_per_s=0.0,
              gravity_m_per_s2=0.0, load_factor=1.0, edge_line_load_n_per_m=None, patch=None)
    fem.plate.annular_plate(inner_radius_m, outer_radius_m, thickness_m, pressure_pa, material)
    fem.inp.write_inp(path, flight_mesh, material, loads, element="HexS2", ends="open")

``fem`` imports ``mesh`` at most, never ``wear`` or ``cases``: the traction arrives as a
plain callable ``traction(r_m) -> (pressure_pa, shear_pa)``. See docs/fem.md.

Modules: ``analysis`` (``solve``: assembly, solve, recovery), ``assembly`` (batched element stiffness
as 3 x 3 node blocks), ``blocks`` (the node-block pattern, the constraint map, the upper-triangle
scatter PARDISO reads), ``cells`` and ``facets`` (cell and facet quadrature data of a morphed mesh),
``constraints`` (clamp and periodic ends), ``elements`` (the elements offered, their quadrature),
``loads`` (:class:`Loads`: traction, pressure, contact patch, centrifugal and gravity loads),
``topologies`` (the :class:`Topology` a solve caches: DOF numbering, pattern, constraints),
``material``, ``meshlike`` (what a flight mesh must offer), ``recovery`` (stresses at quadrature points
and vertices), ``shaft`` and ``weld`` (the shaft's side: nodal forces, reactions, the linearised weld
stress), ``sections`` (linearised stress on through-thickness lines), ``plate`` (the closed-form annular
plate), ``solvers`` (the direct solvers and the memory guard),
``pardiso`` (MKL PARDISO through ctypes on the block triangle: one solve, the kept analysis), ``cache``, ``store`` (topologies kept in
memory and on disk), ``threads`` (the element loops' worker threads), ``inp`` (the CalculiX deck),
``errors``.
"""

from . import constraints  # noqa: F401  (fem.constraints, as callers use it)
from .analysis import ENDS, StressResult, solve, topology
from .elements import ELEMENTS, REFUSED, element_spec
from .errors import FemError
from .loads import Loads
from .material import Material
from .plate import PlateResult, annular_plate, kirchhoff_coefficients

__all__ = [
    "ELEMENTS",
    "ENDS",
    "REFUSED",
    "FemError",
    "Loads",
    "Material",
    "PlateResult",
    "StressResult",
    "annular_plate",
    "element_spec",
    "kirchhoff_coefficients",
    "solve",
    "topology",
]
