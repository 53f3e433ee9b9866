"""Inspection files: every malformed file is refused with one line naming the fault."""

from pathlib import Path

import numpy as np
import pytest

from cases import load_case
from cases.input.errors import CaseError
from cases.input import adapters
from cases.input.inspection import Inspection, read_inspections
from cases.report.outputs import staged_output

CASE = Path(__file__).resolve().parents[1] / "cases" / "lx200.toml"


def read_inspection(path, case) -> Inspection:
    """The latest inspection of a file, its thickness capped at the new flight's (the tests' view of
    one campaign; ``cases.input.inspection.read_inspections`` reads every campaign as measured)."""
    last = read_inspections(path, case)[-1]
    t0 = adapters.nominal_thickness(case, last.radius_m)
    return Inspection(
        radius_m=last.radius_m,
        thickness_m=np.minimum(last.thickness_m, t0),
        operating_hours=last.operating_hours,
        source=last.source,
        date=last.date,
    )


def _write(tmp_path, body: str) -> Path:
    p = tmp_path / "insp.csv"
    p.write_text(body)
    return p


@pytest.fixture(scope="module")
def case():
    return load_case(CASE)


def test_valid_file_round_trips(tmp_path, case):
    p = _write(tmp_path, "# measured 2026-11\nradius_m,thickness_m,operating_hours\n"
                         "0.02,0.008,500\n0.06,0.0075,500\n0.1,0.004,500\n")
    insp = read_inspection(p, case)
    np.testing.assert_allclose(insp.radius_m, [0.02, 0.06, 0.1])
    np.testing.assert_allclose(insp.thickness_m, [0.008, 0.0075, 0.004])
    assert insp.operating_hours == 500.0


@pytest.mark.parametrize("body, match", [
    ("radius_m,thickness_m\n0.02,0.008\n0.1,0.007\n", r"missing operating_hours"),
    ("radius_m,thickness_m,operating_hours\n# no readings\n", r"rows = 0"),
    ("radius_m,thickness_m,operating_hours\n-0.02,0.008,10\n0.1,0.007,10\n", r"row 1: radius_m = -0.02"),
    # issue 23: readings at any radii on the flight, in any order; off the flight is refused
    ("radius_m,thickness_m,operating_hours\n0.02,0.008,10\n0.105,0.007,10\n",
     r"row 2: radius_m = 0.105: allowed \[0.02, 0.1\] \(a reading on the flight"),
    ("radius_m,thickness_m,operating_hours\n0.02,0.009,10\n0.1,0.007,10\n", r"row 1: thickness_m = 0.009"),
    ("radius_m,thickness_m,operating_hours\n0.02,0.008,10\n0.1,-0.001,10\n", r"row 2: thickness_m = -0.001"),
    ("radius_m,thickness_m,operating_hours\n25,0.008,10\n90,0.007,10\n", r"25 looks like millimetres"),
    ("radius_m,thickness_m,operating_hours\n0.02,abc,10\n0.1,0.007,10\n", r"thickness_m = 'abc'"),
])
def test_bad_inspection_files(tmp_path, case, body, match):
    with pytest.raises(CaseError, match=match):
        read_inspection(_write(tmp_path, body), case)


def test_staged_output_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "run"
    with pytest.raises(RuntimeError):
        with staged_output(target) as d:
            (d / "summary.json").write_text("{}")
            raise RuntimeError("boom")
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_staged_output_keeps_previous_results(tmp_path):
    target = tmp_path / "run"
    for n in range(2):
        with staged_output(target) as d:
            (d / "n.txt").write_text(str(n))
    assert (target / "n.txt").read_text() == "1"
    old = [p for p in tmp_path.iterdir() if p.name.startswith("run.old-")]
    assert len(old) == 1 and (old[0] / "n.txt").read_text() == "0"
