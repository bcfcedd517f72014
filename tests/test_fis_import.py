"""scara_pin.fuzzy.fis_import: hand-written .fis/.fll files against pyfuzzylite, round trips, errors.

The files in ``tests/data`` were written by hand (not by the exporter). pyfuzzylite skips
rules whose activation is below ``fuzzylite.lib.abs_tolerance`` (1e-5 by default); it is set
to 0 so that a correct engine agrees to rounding.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from scara_pin.core.exceptions import FISFormatError, FISUnsupportedError, ParameterError
from scara_pin.fuzzy.fis_import import MAX_FILE_BYTES, MAX_TERMS, load_fis, parse_fis, parse_fll
from scara_pin.fuzzy.tsk import (
    Bell,
    FuzzyInput,
    Gaussian2,
    Trapezoid,
    Triangle,
    TSKFis,
    TSKOutput,
    thesis_fis,
)

if os.environ.get("CI") == "true":
    import fuzzylite as fl  # CI installs the test extra: a missing oracle must fail, not skip
else:
    fl = pytest.importorskip("fuzzylite")

Array = NDArray[np.float64]
DATA = Path(__file__).parent / "data"
HAND_WRITTEN = ("servo_gauss2_bell", "sparse_wtsum", "mixed_gauss")
WITH_FIS = ("servo_gauss2_bell", "sparse_wtsum")


@pytest.fixture
def exact_fuzzylite() -> Iterator[None]:
    saved = fl.lib.abs_tolerance
    fl.lib.abs_tolerance = 0.0
    yield
    fl.lib.abs_tolerance = saved


def sample_points(fis: TSKFis, n: int = 400) -> tuple[Array, Array]:
    """Seeded random points inside the universes plus the corners and term breakpoints."""
    rng = np.random.default_rng(7)
    (l1, h1), (l2, h2) = (v.universe for v in fis.inputs)
    x1 = np.concatenate((rng.uniform(l1, h1, n), [l1, h1, l1, h1, 0.5 * (l1 + h1)]))
    x2 = np.concatenate((rng.uniform(l2, h2, n), [l2, l2, h2, h2, 0.5 * (l2 + h2)]))
    return x1, x2


def fuzzylite_outputs(fll: str, x1: Array, x2: Array) -> Array:
    engine: Any = fl.FllImporter().from_string(fll)
    in1, in2 = engine.input_variables
    out = engine.output_variables[0]
    u = np.empty(x1.size)
    for k, (a, b) in enumerate(zip(x1.tolist(), x2.tolist(), strict=True)):  # pyfuzzylite 7 is scalar
        in1.value, in2.value = a, b
        engine.process()
        u[k] = out.value
    return u


@pytest.mark.parametrize("name", HAND_WRITTEN)
@pytest.mark.usefixtures("exact_fuzzylite")
def test_hand_written_fll_agrees_with_pyfuzzylite(name: str) -> None:
    text = (DATA / f"{name}.fll").read_text()
    fis = load_fis(DATA / f"{name}.fll")
    x1, x2 = sample_points(fis)
    ours, ref = fis.evaluate(x1, x2), fuzzylite_outputs(text, x1, x2)
    fires = np.isfinite(ref)  # fuzzylite returns its default (nan) where no rule fires
    assert fires.sum() > 0.8 * x1.size
    np.testing.assert_allclose(ours[fires], ref[fires], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(ours[~fires], 0.0)  # only the weighted sum can have none firing
    assert fis.defuzzifier == "wtsum" or fires.all()


@pytest.mark.parametrize("name", WITH_FIS)
def test_hand_written_fis_equals_the_fll_of_the_same_system(name: str) -> None:
    a, b = load_fis(DATA / f"{name}.fis"), load_fis(DATA / f"{name}.fll")
    np.testing.assert_array_equal(a.rules, b.rules)
    np.testing.assert_array_equal(a.rule_weights, b.rule_weights)
    assert (a.and_method, a.defuzzifier, a.name) == (b.and_method, b.defuzzifier, b.name)
    assert [v.terms for v in a.inputs] == [v.terms for v in b.inputs]
    x1, x2 = sample_points(a)
    np.testing.assert_array_equal(a.evaluate(x1, x2), b.evaluate(x1, x2))


def test_the_hand_written_files_use_what_they_claim() -> None:
    servo, sparse, mixed = (load_fis(DATA / f"{n}.fll") for n in HAND_WRITTEN)
    kinds = {type(t).__name__ for v in servo.inputs for t in v.terms}
    assert kinds == {"Gaussian2", "Bell"} and servo.output.order == 1 and servo.and_method == "product"
    assert servo.rule_weights is not None and sorted(set(servo.rule_weights.ravel())) == [0.5, 0.8, 1.0]
    assert sparse.defuzzifier == "wtsum" and sparse.rule_weights is not None
    assert int((sparse.rule_weights == 0).sum()) == 12 - 7  # five term pairs have no rule
    assert not any(f.has_fast_path for f in (servo, sparse, mixed))
    assert mixed.rule_weights is not None and mixed.rule_weights[0, 1] == 0.0


@pytest.mark.parametrize("name", HAND_WRITTEN)
@pytest.mark.usefixtures("exact_fuzzylite")
def test_round_trip_through_both_exporters(name: str) -> None:
    fis = load_fis(DATA / f"{name}.fll")
    x1, x2 = sample_points(fis)
    u = fis.evaluate(x1, x2)
    for again in (parse_fll(fis.to_fll()), parse_fis(fis.to_fis())):
        np.testing.assert_array_equal(again.rules, fis.rules)
        np.testing.assert_array_equal(again.rule_weights, fis.rule_weights)
        np.testing.assert_array_equal(again.evaluate(x1, x2), u)
    ref = fuzzylite_outputs(fis.to_fll(), x1, x2)
    fires = np.isfinite(ref)
    np.testing.assert_allclose(u[fires], ref[fires], rtol=0, atol=1e-12)


def test_thesis_fis_round_trip_keeps_the_fast_path() -> None:
    fis = thesis_fis("product")
    for again in (parse_fll(fis.to_fll()), parse_fis(fis.to_fis())):
        assert again.has_fast_path and again.and_method == "product"
        x = np.linspace(-90.0, 90.0, 37)
        np.testing.assert_array_equal(again.evaluate(x[:, None], x), fis.evaluate(x[:, None], x))


def test_new_membership_functions_follow_their_formulas() -> None:
    x = np.linspace(-3.0, 3.0, 61)
    bell = Bell(0.5, 0.8, 1.7)
    np.testing.assert_allclose(bell(x), 1.0 / (1.0 + np.abs((x - 0.5) / 0.8) ** 3.4), rtol=1e-15)
    g2 = Gaussian2(-0.5, 0.4, 1.0, 0.7)
    left = np.where(x < -0.5, np.exp(-((x + 0.5) ** 2) / (2 * 0.16)), 1.0)
    right = np.where(x > 1.0, np.exp(-((x - 1.0) ** 2) / (2 * 0.49)), 1.0)
    np.testing.assert_allclose(g2(x), left * right, rtol=1e-14)
    assert g2.peak == 0.25 and bell.peak == 0.5
    for bad in (lambda: Bell(0.0, 0.0, 1.0), lambda: Bell(0.0, 1.0, -1.0), lambda: Gaussian2(0, 0, 1, 1)):
        with pytest.raises(ParameterError):
            bad()


def test_rule_weights_and_weighted_sum_in_the_engine() -> None:
    base = thesis_fis()
    weights = np.random.default_rng(3).uniform(0.2, 1.0, (5, 5))
    x1, x2 = np.array([-70.0, 3.0, 44.0]), np.array([10.0, -80.0, 60.0])
    m1, m2 = (np.array([t(x) for t in v.terms]) for v, x in zip(base.inputs, (x1, x2), strict=True))
    w = np.minimum(m1[:, None, :], m2[None, :, :]) * weights[:, :, None]
    z = base.output.constants[base.rules][:, :, None]
    for defuzz, expected in (("wtaver", (w * z).sum((0, 1)) / w.sum((0, 1))), ("wtsum", (w * z).sum((0, 1)))):
        fis = TSKFis(base.inputs, base.output, base.rules, rule_weights=weights, defuzzifier=defuzz)  # type: ignore[arg-type]
        assert not fis.has_fast_path
        np.testing.assert_allclose(fis.evaluate(x1, x2), expected, rtol=1e-14)


def test_zero_weights_that_leave_a_hole_are_rejected() -> None:
    base = thesis_fis()
    weights = np.ones((5, 5))
    weights[2, 2] = 0.0  # only ZE/ZE fires at the origin
    with pytest.raises(ParameterError, match="no rule with a positive weight fires"):
        TSKFis(base.inputs, base.output, base.rules, rule_weights=weights)
    with pytest.raises(ParameterError, match="rule_weights"):
        TSKFis(base.inputs, base.output, base.rules, rule_weights=np.full((5, 5), 2.0))


def changed_line(old: str, new: str) -> int:
    """Number of the first line where ``new`` differs from ``old``."""
    pairs = zip(old.splitlines(), new.splitlines(), strict=True)
    return next(i for i, (a, b) in enumerate(pairs, start=1) if a != b)


def fll_text() -> str:
    return (DATA / "servo_gauss2_bell.fll").read_text()


def fis_text() -> str:
    return (DATA / "servo_gauss2_bell.fis").read_text()


@pytest.mark.parametrize(
    ("fmt", "old", "new", "message"),
    [
        (
            "fll",
            "term: zero Bell 0.0 0.35 2.5",
            "term: zero Blob 0.0 0.35 2.5",
            "unknown membership function 'Blob'",
        ),
        ("fll", "term: zero Bell 0.0 0.35 2.5", "term: zero Bell 0.0 0.35", "Bell takes 3 parameters, got 2"),
        ("fll", "then torque is hold", "then torque is hodl", "output term 'hodl'"),
        (
            "fll",
            "err is zero and rate is steady",
            "err is zero and rate is stedy",
            "term 'stedy' of input 'rate'",
        ),
        ("fll", "range: -2.0 2.0", "range: -2.0 nan", "expected numbers"),
        ("fll", "push_neg with 0.8", "push_neg with 1.5", "rule weight"),
        ("fis", "1 1, 1 (1) : 1", "1 1, 1 (1 2) : 1", "rule weight '1 2' must be a number in [0, 1]"),
        ("fll", "if err is pos and rate is speed_up", "if err is neg and rate is slow_down", "second rule"),
        (
            "fis",
            "MF2='zero':'gbellmf',[0.35 2.5 0]",
            "MF2='zero':'bellmf',[0.35 2.5 0]",
            "unknown membership function 'bellmf'",
        ),
        (
            "fis",
            "MF2='zero':'gbellmf',[0.35 2.5 0]",
            "MF2='zero':'gbellmf',[0.35 2.5]",
            "gbellmf takes 3 parameters, got 2",
        ),
        ("fis", "3 3, 3 (1) : 1", "3 4, 3 (1) : 1", "MF 4 of input 'rate', which has 3"),
        ("fis", "2 2, 2 (1) : 1", "2 2, 7 (1) : 1", "output MF 7"),
        ("fis", "MF1='neg':'gauss2mf',[0.3 -1 0.25 -0.6]", "MF1='neg':'gauss2mf',[0 -1 0.25 -0.6]", "sigma"),
        (
            "fis",
            "MF1='push_neg':'linear',[2 0.5 -3]",
            "MF1='push_neg':'linear',[2 0.5]",
            "linear output takes 3",
        ),
    ],
)
def test_malformed_files_name_the_line(fmt: str, old: str, new: str, message: str) -> None:
    text = fll_text() if fmt == "fll" else fis_text()
    assert old in text
    bad = text.replace(old, new, 1)
    parse = parse_fll if fmt == "fll" else parse_fis
    with pytest.raises(FISFormatError, match=re.escape(message)) as err:
        parse(bad, "hand.x")
    assert not isinstance(err.value, FISUnsupportedError) or "second rule" in message
    assert f"hand.x, line {changed_line(text, bad)}:" in str(err.value)


def test_truncated_files_are_reported() -> None:
    """A .fis declares its counts, so any cut is caught; an .fll cut before its rules or mid-line."""
    lines = fis_text().splitlines()
    for cut in range(3, len(lines) - 1, 4):
        with pytest.raises(FISFormatError, match=r"truncated|declares"):
            parse_fis("\n".join(lines[:cut]))
    text = fll_text()
    for cut_at in ("RuleBlock: servo", "OutputVariable: torque", "InputVariable: rate"):
        with pytest.raises(FISFormatError, match="truncated"):
            parse_fll(text[: text.index(cut_at)])
    for cut_at in ("rate is steady then", "Bell 0.0 0.35"):
        with pytest.raises(FISFormatError, match="line"):
            parse_fll(text[: text.index(cut_at) + 9])


@pytest.mark.parametrize(
    ("fmt", "old", "new", "feature"),
    [
        ("fis", "Type='sugeno'", "Type='mamdani'", "Mamdani system"),
        ("fis", "NumInputs=2", "NumInputs=3", "NumInputs=3"),
        ("fis", "2 2, 2 (1) : 1", "2 2, 2 (1) : 2", "an OR rule"),
        ("fis", "2 2, 2 (1) : 1", "2 -2, 2 (1) : 1", "a negated term"),
        ("fis", "2 2, 2 (1) : 1", "2 0, 2 (1) : 1", "ignores an input"),
        ("fis", "DefuzzMethod='wtaver'", "DefuzzMethod='centroid'", "DefuzzMethod='centroid'"),
        ("fis", "MF2='hold':'constant',[0.25]", "MF2='hold':'trimf',[0 1 2]", "a Mamdani output term"),
        ("fll", "err is zero and rate is steady", "err is zero or rate is steady", "an OR rule"),
        ("fll", "err is zero and rate is steady", "err is very zero and rate is steady", "the hedge 'very'"),
        ("fll", "err is zero and rate is steady", "err is not zero and rate is steady", "the hedge 'not'"),
        ("fll", "WeightedAverage TakagiSugeno", "Centroid 100", "defuzzifier 'Centroid 100'"),
        ("fll", "term: hold Constant 0.25", "term: hold Triangle 0 1 2", "a Mamdani output term"),
        ("fll", "conjunction: AlgebraicProduct", "conjunction: BoundedDifference", "conjunction"),
        ("fll", "activation: General", "activation: Highest 2", "activation"),
        (
            "fll",
            "term: zero Bell 0.0 0.35 2.5",
            "term: zero Sigmoid 0.0 5.0",
            "membership function 'Sigmoid'",
        ),
    ],
)
def test_unsupported_features_are_named_with_their_line(fmt: str, old: str, new: str, feature: str) -> None:
    text = fll_text() if fmt == "fll" else fis_text()
    assert old in text
    bad = text.replace(old, new, 1)
    parse = parse_fll if fmt == "fll" else parse_fis
    with pytest.raises(FISUnsupportedError, match=re.escape(feature)) as err:
        parse(bad, "hand.x")
    assert f"hand.x, line {changed_line(text, bad)}:" in str(err.value)
    assert "not supported" in str(err.value)


def test_a_pipe_device_or_wrong_type_is_refused(tmp_path: Path) -> None:
    pipe = tmp_path / "pipe.fis"
    os.mkfifo(pipe)  # opening it would block for ever
    for path in (pipe, Path("/dev/zero")):
        with pytest.raises(FISFormatError, match="is not a regular file"):
            load_fis(path)
    with pytest.raises(FISFormatError, match="must be a str or path-like, got 5"):
        load_fis(5)  # type: ignore[arg-type]
    for parse in (parse_fis, parse_fll):
        with pytest.raises(FISFormatError, match="the text must be a str, got bytes"):
            parse(b"[System]")  # type: ignore[arg-type]


def test_input_size_is_bounded(tmp_path: Path) -> None:
    big = tmp_path / "big.fll"
    big.write_bytes(b"#" * (MAX_FILE_BYTES + 1))
    with pytest.raises(FISFormatError, match="larger than"):
        load_fis(big)
    many = "\n".join(f"  term: t{k} Triangle {k} {k + 1} {k + 2}" for k in range(MAX_TERMS + 1))
    text = fll_text().replace("  term: slow_down Bell -2.0 1.1 1.5", many, 1)
    with pytest.raises(FISFormatError, match=f"more than {MAX_TERMS} terms"):
        parse_fll(text)
    with pytest.raises(FISFormatError, match="unknown suffix"):
        load_fis(tmp_path / "x.txt")
    with pytest.raises(FISFormatError, match="cannot read"):
        load_fis(tmp_path / "missing.fis")


def test_coverage_errors_of_imported_inputs_carry_the_line() -> None:
    text = fis_text().replace("MF2='zero':'gbellmf',[0.35 2.5 0]", "MF2='zero':'trimf',[-0.1 0 0.1]")
    text = text.replace("[0.3 -1 0.25 -0.6]", "[0.01 -1 0.01 -0.9]").replace(
        "[0.25 0.6 0.3 1]", "[0.01 0.9 0.01 1]"
    )
    with pytest.raises(FISFormatError, match=r"line 15: input 'err': no term covers"):  # [Input1]
        parse_fis(text)


def test_shoulders_and_infinities_parse() -> None:
    fis = load_fis(DATA / "sparse_wtsum.fis")
    low = fis.inputs[0].terms[0]
    assert isinstance(low, Trapezoid) and low.edges[:2] == (-math.inf, -math.inf)
    assert isinstance(fis.inputs[0].terms[1], Triangle)
    terms = (Triangle(-1.0, 0.0, 1.0), Triangle(0.0, 1.0, 2.0))
    one, two = (FuzzyInput(name, (0.0, 1.0), terms, ("a", "b")) for name in ("u", "w"))
    fis2 = TSKFis((one, two), TSKOutput("z", ("p",), np.array([1.0])), np.zeros((2, 2), dtype=np.intp))
    assert float(parse_fll(fis2.to_fll()).evaluate(0.3, 0.6)) == 1.0


def test_cli_track_runs_an_imported_fis(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from scara_pin.cli.main import main

    fll = tmp_path / "thesis.fll"
    fll.write_text(thesis_fis().to_fll())
    args = ["track", "--duration", "1", "--json"]
    assert main([*args, "--controller", "fuzzy-ct-i", "--fis", str(fll)]) == 0
    with_file = json.loads(capsys.readouterr().out)
    assert main([*args, "--controller", "fuzzy-ct-i"]) == 0
    builtin = json.loads(capsys.readouterr().out)
    assert with_file["controller"] == "fuzzy-ct-i" and with_file["joints"] == builtin["joints"]
    assert main([*args, "--fis", str(DATA / "servo_gauss2_bell.fis")]) == 0  # another FIS, other numbers
    assert json.loads(capsys.readouterr().out)["joints"] != builtin["joints"]
    broken = tmp_path / "broken.fis"
    broken.write_text(fis_text().replace("Type='sugeno'", "Type='mamdani'"))
    assert main([*args, "--fis", str(broken)]) == 2
    assert "Mamdani" in capsys.readouterr().err
    assert main([*args, "--controller", "pid", "--fis", str(fll)]) == 2


def test_a_rule_coefficient_that_overflows_float64_is_a_format_error() -> None:
    text = fis_text()
    old = "MF1='push_neg':'linear',[2 0.5 -3]"
    assert old in text
    with pytest.raises(
        FISFormatError, match=r"hand\.fis, line \d+: output 'torque': consequents up to 1e\+308"
    ):
        parse_fis(text.replace(old, "MF1='push_neg':'linear',[1e308 0.5 -3]"), "hand.fis")
    with pytest.raises(FISFormatError, match=r"summed over the \d+ rules, overflow float64"):
        parse_fis(text.replace(old, "MF1='push_neg':'linear',[2 0.5 -1e308]"), "hand.fis")
