"""A cheap start (issue 13): a default life prediction imports neither scipy.stats, scipy.optimize
nor scipy.spatial (0.15-0.5 s each on this machine, measured with ``python -X importtime``), nor
scipy.special (0.045 s, wear.fluctuation's own scaled Bessel functions instead), nor the other
commands' modules (the sweep's sqlite3 and multiprocessing), and the math the case validation
uses instead agrees with scipy.stats."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
from scipy import stats

from cases.input.distributions import Uncertain

ROOT = Path(__file__).resolve().parents[1]


def test_a_default_life_imports_no_heavy_scipy_module():
    code = ("import sys, io, contextlib\n"
            "from cases.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    assert main(['life', 'cases/lx200.toml', '--no-output', '-q']) == 0\n"
            "print(sorted(m for m in ('scipy.stats', 'scipy.optimize', 'scipy.spatial', 'scipy.special',\n"
            "                     'cases.sweep', 'cases.commands.sweep', 'sqlite3') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"


@pytest.mark.parametrize("u,frozen", [
    (Uncertain("k", "normal", (("mean", 1.0), ("sd", 0.3)), 0.2, 2.0), stats.norm(loc=1.0, scale=0.3)),
    (Uncertain("k", "lognormal", (("median", 2e-6), ("factor_95", 3.0)), 1e-6, 1e-5),
     stats.lognorm(s=math.log(3.0) / 1.959963984540054, scale=2e-6)),
    (Uncertain("k", "uniform", (("lo", 1.0), ("hi", 3.0)), 0.5, 2.5), stats.uniform(loc=1.0, scale=2.0)),
])
def test_mass_bounds_in_math_equal_scipy_stats(u, frozen):
    fa, fb = u.mass_bounds()
    assert fa == pytest.approx(float(frozen.cdf(u.lo)), rel=1e-12, abs=1e-300)
    assert fb == pytest.approx(float(frozen.cdf(u.hi)), rel=1e-12)
