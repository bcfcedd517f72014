"""The assumptions registry: values read from the code, JSON form, CLI header and --json."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from scara_pin.cli.main import main
from scara_pin.control.controllers import Controller, FuzzyGains
from scara_pin.fuzzy.tsk import THESIS_OUTPUT_CONSTANTS
from scara_pin.report.assumptions import DEFAULT_DURATION, REGISTRY, AssumedValue
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.thesis.parameters import ASSUMPTIONS

REPO = Path(__file__).resolve().parents[1]


def test_values_are_the_code_defaults() -> None:
    traj = ThesisTrajectory()
    assert REGISTRY["scenario.amplitude"].value == list(traj.amplitude)
    assert REGISTRY["scenario.frequency"].value == list(traj.omega)
    assert REGISTRY["scenario.ramp_rate"].value == list(traj.rate)
    assert REGISTRY["control_period"].value == Controller.period
    assert REGISTRY["duration"].value == DEFAULT_DURATION
    g = FuzzyGains.from_bandwidth()
    assert REGISTRY["gains.fuzzy-ct"].value["G7,G8,G9"] == g.output.tolist()
    consequents = REGISTRY["fis.consequents"].value
    assert "PS" not in consequents  # PS = 0.0431 is printed in the thesis, the rest is assumed
    assert consequents["PL"] == THESIS_OUTPUT_CONSTANTS[4]


def test_plant_entries_are_the_assumed_parameters_only() -> None:
    plant = REGISTRY["plant"].value
    assumed = {a.field for a in ASSUMPTIONS if a.source.startswith("assumed")}
    assert set(plant) == assumed
    assert "g0" not in plant and "l1, l2" not in plant  # thesis values (A.46, Table 4.1)


def test_every_entry_says_why_and_where_the_thesis_leaves_it_open() -> None:
    assert len(REGISTRY) >= 20
    keys = [a.key for a in REGISTRY]
    assert len(set(keys)) == len(keys)
    for a in REGISTRY:
        assert isinstance(a, AssumedValue)
        assert a.unit and len(a.why) > 10 and len(a.thesis) > 10 and a.where, a.key
        assert re.search(r"§|Fig\.|Table|ch\.|eq", a.thesis), f"{a.key}: no thesis passage cited"
    with pytest.raises(KeyError, match="no assumption"):
        REGISTRY["nope"]


def test_json_form_round_trips() -> None:
    d = json.loads(json.dumps(REGISTRY.to_dict()))
    assert set(d) == {a.key for a in REGISTRY}
    assert set(d["start_state"]) == {"value", "unit", "why", "thesis", "where"}
    assert REGISTRY.markdown().count("\n") == len(REGISTRY) + 2


def test_track_json_carries_the_assumptions(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["track", "--duration", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["assumptions"] == json.loads(json.dumps(REGISTRY.to_dict()))


def test_track_table_header_names_the_assumptions(capsys: pytest.CaptureFixture[str]) -> None:
    def assumptions_line() -> str:  # in the run header, before the tables
        lines = capsys.readouterr().out.splitlines()
        header = lines[: lines.index("")]
        return next(line for line in header if line.startswith("assumed, not given by the thesis:"))

    assert main(["track", "--duration", "1", "--reading", "velocity"]) == 0
    assert "0.5 sin(1 t) rad" in assumptions_line()
    assert main(["track", "--duration", "1", "--scenario", "p2p"]) == 0
    line = assumptions_line()
    assert "the p2p scenario's values; 1 s" in line and "sin" not in line


LABELS = re.compile(
    r"\(thesis\)|thesis ramp|beating the thesis|beats the thesis|thesis (start|initial|gains)"
)
"""Phrases that call an assumed value the thesis's own."""
LEAD_OWNED = {"src/scara_pin/sim/simulation.py", "src/scara_pin/sim/batch.py"}
"""The engine files, whose wording the engine owner fixes with the engine rewrite."""


def test_nothing_assumed_is_labelled_thesis() -> None:
    paths = [
        *REPO.glob("src/scara_pin/**/*.py"),
        *REPO.glob("notebooks/*.ipynb"),
        *REPO.glob("docs/*.md"),
        *REPO.glob("scripts/*.py"),
        REPO / "README.md",
    ]
    hits = [
        f"{p.relative_to(REPO)}: {m.group(0)}"
        for p in paths
        if str(p.relative_to(REPO)) not in LEAD_OWNED
        for m in LABELS.finditer(p.read_text(encoding="utf-8"))
    ]
    assert hits == []
