"""Isotropic linear-elastic material of the flight."""

from __future__ import annotations

from dataclasses import dataclass

from .errors import out_of_range


@dataclass(frozen=True)
class Material:
    """Isotropic steel: Young's modulus, Poisson's ratio, density (SI)."""

    youngs_modulus_pa: float = 2.06e11
    poisson_ratio: float = 0.3
    density_kg_per_m3: float = 7800.0

    def __post_init__(self) -> None:
        if not 1e6 <= self.youngs_modulus_pa <= 1e13:
            raise out_of_range("material.youngs_modulus_pa", self.youngs_modulus_pa, "[1e6, 1e13]")
        if not 0.0 <= self.poisson_ratio < 0.5:
            raise out_of_range("material.poisson_ratio", self.poisson_ratio, "[0, 0.5)")
        if not self.density_kg_per_m3 >= 0.0:
            raise out_of_range("material.density_kg_per_m3", self.density_kg_per_m3, "[0, inf)")

    @property
    def lame_lambda_pa(self) -> float:
        e, nu = self.youngs_modulus_pa, self.poisson_ratio
        return e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))

    @property
    def shear_modulus_pa(self) -> float:
        return self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
