"""The library gives the CLI's answer (issue 21, item 3): ``cases.run_life(case).summary()`` is the dict
``flightlife life --json --no-output`` prints, for every shipped life case (and from an inspection),
everything but the wall-clock seconds."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import cases
from cases.cli import main
from cases.report.outputs import json_text

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted(p.name for p in (ROOT / "cases").glob("*.toml") if not p.name.startswith("sweep"))


def _cli(capsys, argv) -> dict:
    capsys.readouterr()
    assert main(["life", *argv, "--json", "--no-output", "-q"]) == 0
    return json.loads(capsys.readouterr().out)


def _same(lib: dict, cli: dict) -> None:
    lib, cli = dict(lib), dict(cli)
    assert set(lib.pop("seconds")) == set(cli.pop("seconds"))  # timings differ run to run, their keys do not
    assert lib == cli


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
def test_the_library_gives_the_clis_summary_for_every_shipped_case(capsys, name):
    path = str(ROOT / "cases" / name)
    cli = _cli(capsys, [path])
    result = cases.run_life(path)
    _same(json.loads(json_text(result.summary())), cli)
    assert result.summary()["life_hours"] == cli["life_hours"] > 0.0  # a real life, equal to the bit


def test_overrides_and_an_inspection_as_the_cli_takes_them(capsys):
    path, insp = str(ROOT / "cases" / "lx200.toml"), str(ROOT / "cases" / "lx200_inspection.csv")
    cli = _cli(capsys, [path, "--set", "operation.speed_rpm=300", "--inspection", insp])
    by_path = cases.run_life(path, {"operation.speed_rpm": 300}, inspection=insp)
    _same(json.loads(json_text(by_path.summary())), cli)
    loaded = cases.run_life(cases.load_case(path), ["operation.speed_rpm=300"], inspection=insp)
    assert loaded.summary()["remaining_hours"] == cli["remaining_hours"]
    assert cli["overrides"] == ["operation.speed_rpm=300"] and cli["inspection_fit"] is not None


@pytest.mark.slow
def test_the_distribution_entry_gives_the_clis_summary(capsys):
    """``cases.run_life_samples`` against ``flightlife life --samples 16 --executor serial --json``: the same
    distribution, plan and indices (everything but the wall-clock seconds)."""
    path = str(ROOT / "cases" / "lx200.toml")
    capsys.readouterr()
    assert main(["life", path, "--samples", "16", "--by", "800", "--executor", "serial", "--json", "--no-output",
                 "-q"]) == 0
    cli = json.loads(capsys.readouterr().out)
    from cases.sweep import Backend

    lib = json.loads(json_text(cases.run_life_samples(path, samples=16, by=[800.0], backend=Backend("serial"))
                               .summary()))
    lib["cost"].pop("seconds"), cli["cost"].pop("seconds")
    assert lib == cli
    assert 0.0 < cli["statistics"]["p_fail_by"]["800"] < 1.0  # a distribution, not one life
