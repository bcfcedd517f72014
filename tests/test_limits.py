"""Limits before allocation (issue 16): named defaults, raised by the user, checked in milliseconds."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from scara_pin import URDF_PATH, load_robot
from scara_pin.cli.main import main
from scara_pin.control.controllers import FuzzyComputedTorque, FuzzyGains
from scara_pin.core.exceptions import LimitExceededError, ParameterError, SweepSpecError
from scara_pin.core.limits import (
    LIMITS,
    check_count,
    check_steps,
    get_limit,
    limits_markdown,
    raised_limits,
    set_limit,
)
from scara_pin.fuzzy.tsk import thesis_fis
from scara_pin.model.model_checks import check_model
from scara_pin.sim.batch import simulate_batch
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.sweep.runner import load_spec
from scara_pin.sweep.variables import Sample


def test_defaults_overrides_and_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    assert get_limit("steps") == LIMITS["steps"].default
    monkeypatch.setenv("SCARA_PIN_LIMIT_STEPS", "5_000_000")
    assert get_limit("steps") == 5_000_000
    with raised_limits(steps=7):
        assert get_limit("steps") == 7  # Python beats the environment
    assert get_limit("steps") == 5_000_000
    monkeypatch.setenv("SCARA_PIN_LIMIT_STEPS", "many")
    with pytest.raises(ParameterError, match="SCARA_PIN_LIMIT_STEPS"):
        get_limit("steps")
    with pytest.raises(ParameterError, match="unknown limit"):
        set_limit("stepz", 3)
    for bad in (0, -1, 2.5, True, "9"):
        with pytest.raises(ParameterError, match=">= 1"):
            set_limit("steps", bad)  # type: ignore[arg-type]


def test_error_names_the_limit_and_how_to_raise_it() -> None:
    with pytest.raises(LimitExceededError) as info:
        check_steps(float("nan"))
    assert info.value.limit == "steps"
    text = str(info.value)
    assert "set_limit('steps', N)" in text and "SCARA_PIN_LIMIT_STEPS" in text
    assert isinstance(info.value, ValueError)


def test_markdown_lists_every_limit() -> None:
    table = limits_markdown()
    assert all(f"`{name}`" in table for name in LIMITS)


def test_check_count_types() -> None:
    assert check_count("samples", 5) == 5
    for bad in ("10", None, 1.0, True, 0):
        with pytest.raises(ParameterError, match="integer"):
            check_count("samples", bad)


def test_duration_1e6_refused_before_allocating(capsys: pytest.CaptureFixture[str]) -> None:
    robot = load_robot()
    start = time.perf_counter()
    with pytest.raises(LimitExceededError, match="limit steps"):
        simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 1e6)
    assert main(["track", "--duration", "1e6"]) == 2
    assert time.perf_counter() - start < 10.0
    assert "limit steps" in capsys.readouterr().err


def test_batches_records_and_fuzzy_broadcasts_are_refused_before_allocating() -> None:
    robot = load_robot()
    ctrl, fis = FuzzyComputedTorque(robot), thesis_fis()
    cases: list[tuple[str, Callable[[], object]]] = [
        ("batch_robots", lambda: simulate_batch(robot, ctrl, ThesisTrajectory(), 0.01, batch=10**9)),
        # 10 000 robots × 10 001 samples × 3 joints × 4 records: 9.6 GB
        ("record_values", lambda: simulate_batch(robot, ctrl, ThesisTrajectory(), 10.0, batch=10**4)),
        ("fis_points", lambda: fis.evaluate(np.zeros((10**5, 1)), np.zeros((1, 10**5)))),  # 80 GB
        ("fis_points", lambda: fis.rule_firing(np.zeros((3 * 10**4, 1)), np.zeros((1, 3 * 10**4)))),
        ("fis_points", lambda: fis.control_surface(10**6)),
        ("urdf_joints", lambda: FuzzyGains.from_bandwidth(joints=10**12)),
    ]
    for name, call in cases:
        start = time.perf_counter()
        with pytest.raises(LimitExceededError, match=f"limit {name}"):
            call()
        assert time.perf_counter() - start < 5.0, name
    metrics_only = simulate_batch(robot, ctrl, ThesisTrajectory(), 0.01, batch=10**4, record="metrics")
    assert metrics_only.metrics.max_abs_position_error.shape == (10**4, 3)  # the same batch, unrecorded


def test_three_thousand_value_axes_refused_fast(tmp_path: Path) -> None:
    """The v0.1 spec that grew to 24 GB: three 1,000-value axes, 10⁹ rows."""
    values = ", ".join(str(0.001 * i) for i in range(1000))
    spec = tmp_path / "big.toml"
    spec.write_text(f"[grid]\npayload = [{values}]\nmass_error = [{values}]\ncoulomb_scale = [{values}]\n")
    start = time.perf_counter()
    with pytest.raises(LimitExceededError, match="limit sweep_rows") as info:
        load_spec(spec)
    assert time.perf_counter() - start < 2.0
    assert info.value.value == 1e9
    assert isinstance(info.value, LimitExceededError)


def test_checks_of_a_model_are_bounded_in_states(capsys: pytest.CaptureFixture[str]) -> None:
    start = time.perf_counter()
    with pytest.raises(LimitExceededError, match="limit check_states"):
        check_model(URDF_PATH, samples=10**6)  # at the old bound (sample_size): hours and gigabytes
    assert main(["validate", "--samples", "1000000"]) == 2
    assert main(["robots", "--samples", "1000000"]) == 2
    assert time.perf_counter() - start < 10.0
    assert capsys.readouterr().err.count("limit check_states") == 2


def test_sample_and_chunk_limits(tmp_path: Path) -> None:
    with pytest.raises(LimitExceededError, match="sample_size"):
        Sample(10**9, 0, {"payload": ("uniform", 0.0, 1.0)})
    spec = tmp_path / "chunk.toml"
    spec.write_text("[sweep]\nchunk_size = 10000000\n[grid]\npayload = [0.0]\n")
    with pytest.raises(LimitExceededError, match="chunk_rows"):
        load_spec(spec)
    spec.write_text("[sweep]\nduration = 100000.0\n[grid]\npayload = [0.0]\n")
    with pytest.raises(LimitExceededError, match="limit steps"):
        load_spec(spec)


def test_spec_file_size_limit(tmp_path: Path) -> None:
    spec = tmp_path / "padded.toml"
    spec.write_text("# " + "x" * 2**20 + "\n[grid]\npayload = [0.0]\n")
    with pytest.raises(LimitExceededError, match="spec_bytes"):
        load_spec(spec)
    with raised_limits(spec_bytes=2**21):
        assert load_spec(spec).n_rows == 1
    assert not isinstance(SweepSpecError("x"), LimitExceededError)


def test_readme_lists_the_limits() -> None:
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    assert limits_markdown() in readme
