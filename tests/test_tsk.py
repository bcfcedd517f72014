"""Tests of scara_pin.fuzzy.tsk: membership functions, validation, both evaluation paths, exports."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
from numpy.typing import NDArray

from scara_pin.core.exceptions import ParameterError, StateError
from scara_pin.fuzzy.tsk import (
    THESIS_OUTPUT_CONSTANTS,
    THESIS_TERM_NAMES,
    AndMethod,
    Bell,
    EvalPath,
    FuzzyInput,
    Gaussian,
    Gaussian2,
    MembershipFunction,
    Trapezoid,
    Triangle,
    TSKFis,
    TSKOutput,
    thesis_fis,
)

Array = NDArray[np.float64]

# Thesis Table 3.1, transcribed literally: rows = Error, columns = D-Error (NL NS ZE PS PL).
TABLE_3_1 = """
NL NL NL NS ZE
NL NL NS ZE PS
NL NS ZE PS PL
NS ZE PS PL PL
ZE PS PL PL PL
"""
# Thesis App. B.2, transcribed literally as (e, Δe, Position) in the printed order.
APPENDIX_B2 = """
NL NL NL, NL NS NL, NL ZE NL, NL PS NS, NL PL ZE,
NS NL NL, NS NS NL, NS ZE NS, NS PS ZE, NS PL PS,
ZE NL NL, ZE NS NS, ZE ZE ZE, ZE PS PS, ZE PL PL,
PS NL NS, PS NS ZE, PS ZE PS, PS PS PL, PS PL PL,
PL NL ZE, PL NS PS, PL ZE PL, PL PS PL, PL PL PL
"""
LABEL = {name: k for k, name in enumerate(THESIS_TERM_NAMES)}


@pytest.fixture(scope="module")
def fis() -> TSKFis:
    return thesis_fis()


def points(seed: int, n: int, half: float = 200.0) -> tuple[Array, Array]:
    x = np.random.default_rng(seed).uniform(-half, half, (2, n))
    return x[0], x[1]


def ruspini_input(name: str, knots: list[float], lo: float, hi: float) -> FuzzyInput:
    """Shoulders at the ends, triangles between consecutive knots."""
    k = knots
    terms: list[MembershipFunction] = [Trapezoid.left_shoulder(k[0], k[1])]
    terms += [Triangle(k[i - 1], k[i], k[i + 1]) for i in range(1, len(k) - 1)]
    terms.append(Trapezoid.right_shoulder(k[-2], k[-1]))
    return FuzzyInput(name, (lo, hi), tuple(terms), tuple(f"t{i}" for i in range(len(k))))


def uneven_first_order(and_method: AndMethod = "min") -> TSKFis:
    """Uneven Ruspini knots (the np.interp fast path), first-order consequents, 4 x 6 rules."""
    rng = np.random.default_rng(7)
    in1 = ruspini_input("a", [-3.0, -1.0, 0.5, 4.0], -3.0, 4.0)
    in2 = ruspini_input("b", [0.0, 0.1, 0.3, 0.7, 1.5, 2.0], 0.0, 2.0)
    out = TSKOutput(
        "u",
        tuple(f"o{k}" for k in range(24)),
        rng.normal(size=24),
        rng.normal(size=(24, 2)),
    )
    return TSKFis((in1, in2), out, np.arange(24).reshape(4, 6), and_method)


# --- membership functions -------------------------------------------------------------------


def test_membership_shapes_at_known_points() -> None:
    tri = Triangle(-1.0, 0.0, 2.0)
    np.testing.assert_array_equal(tri([-5.0, -1.0, -0.5, 0.0, 1.0, 2.0, 7.0]), [0, 0, 0.5, 1, 0.5, 0, 0])
    trap = Trapezoid(0.0, 1.0, 2.0, 4.0)
    np.testing.assert_array_equal(
        trap([-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 9.0]), [0, 0, 0.5, 1, 1, 0.5, 0, 0]
    )
    left, right = Trapezoid.left_shoulder(-90.0, -45.0), Trapezoid.right_shoulder(45.0, 90.0)
    np.testing.assert_array_equal(left([-1e9, -200.0, -90.0, -67.5, -45.0, 0.0]), [1, 1, 1, 0.5, 0, 0])
    np.testing.assert_array_equal(right([0.0, 45.0, 67.5, 90.0, 200.0, 1e9]), [0, 0, 0.5, 1, 1, 1])
    gauss = Gaussian(1.0, 2.0)
    np.testing.assert_allclose(gauss([1.0, 3.0, -1.0]), [1.0, np.exp(-0.5), np.exp(-0.5)], rtol=1e-15)
    assert tri(np.zeros((2, 3))).shape == (2, 3)
    assert tri(0.0).shape == ()
    assert (left.peak, right.peak, trap.peak, tri.peak) == (-90.0, 90.0, 1.5, 0.0)


def test_membership_rejects_non_finite_x() -> None:
    with pytest.raises(StateError):
        Triangle(0.0, 1.0, 2.0)([0.5, np.nan])


@pytest.mark.parametrize(
    "make",
    [
        lambda: Triangle(0.0, 0.0, 1.0),
        lambda: Triangle(1.0, 0.0, 2.0),
        lambda: Triangle(np.nan, 0.0, 1.0),
        lambda: Triangle(-np.inf, 0.0, 1.0),
        lambda: Trapezoid(0.0, 1.0, 0.5, 2.0),
        lambda: Trapezoid(0.0, 0.0, 1.0, 2.0),
        lambda: Trapezoid(-np.inf, 0.0, 1.0, 2.0),
        lambda: Trapezoid(-np.inf, -np.inf, np.inf, np.inf),
        lambda: Trapezoid(0.0, 1.0, 2.0, np.nan),
        lambda: Gaussian(0.0, 0.0),
        lambda: Gaussian(0.0, -1.0),
        lambda: Gaussian(np.inf, 1.0),
        lambda: Gaussian(0.0, np.inf),
    ],
)
def test_membership_validation(make: object) -> None:
    with pytest.raises(ParameterError):
        make()  # type: ignore[operator]


def test_definitions_are_frozen_and_read_only(fis: TSKFis) -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        fis.and_method = "product"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        Triangle(0.0, 1.0, 2.0).a = 3.0  # type: ignore[misc]
    for arr in (fis.rules, fis.output.constants):
        assert not arr.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0


# --- validation of variables and systems -------------------------------------------------------

TRI3 = (Triangle(-2.0, -1.0, 0.0), Triangle(-1.0, 0.0, 1.0), Triangle(0.0, 1.0, 2.0))


@pytest.mark.parametrize(
    ("universe", "terms", "names", "message"),
    [
        ((-1.0, 1.0), TRI3[::-1], ("a", "b", "c"), "strictly increase"),
        ((-1.0, 1.0), (TRI3[0], TRI3[0], TRI3[2]), ("a", "b", "c"), "strictly increase"),
        ((-1.0, 1.0), (Triangle(-2, -1, -0.2), Triangle(0.2, 1, 2)), ("a", "b"), "no term covers"),
        ((-1.0, 1.0), (Triangle(-2, -1, 0), Triangle(0, 1, 2)), ("a", "b"), r"x = 0\.0"),
        ((-90.0, 90.0), (Gaussian(-90, 5), Gaussian(90, 5)), ("a", "b"), "no term covers"),
        ((1.0, 1.0), TRI3, ("a", "b", "c"), "lo < hi"),
        ((-np.inf, 1.0), TRI3, ("a", "b", "c"), "lo < hi"),
        ((-1.0, 1.0), TRI3, ("a", "b"), "distinct term names"),
        ((-1.0, 1.0), TRI3, ("a", "a", "c"), "distinct term names"),
        ((-1.0, 1.0), TRI3, ("a", "b c", "c"), "identifiers"),
        ((-1.0, 1.0), (TRI3[0], Trapezoid.left_shoulder(0.5, 1.0)), ("a", "b"), "shoulder"),
        ((-1.0, 1.0), (Trapezoid.right_shoulder(-1.0, 0.0), TRI3[2]), ("a", "b"), "shoulder"),
    ],
)
def test_input_validation(
    universe: tuple[float, float], terms: tuple[MembershipFunction, ...], names: tuple[str, ...], message: str
) -> None:
    with pytest.raises(ParameterError, match=message):
        FuzzyInput("x", universe, terms, names)


def test_gaussian_input_with_enough_overlap_is_valid() -> None:
    FuzzyInput("x", (-90.0, 90.0), tuple(Gaussian(m, 20.0) for m in (-90, -45, 0, 45, 90)), THESIS_TERM_NAMES)


@pytest.mark.parametrize(
    ("rules", "message"),
    [
        (np.zeros((5, 4), dtype=int), r"\(5, 5\)"),
        (np.zeros((5, 5)), "integer"),
        (np.full((5, 5), 5), "0..4"),
        (np.full((5, 5), -1), "0..4"),
        ([[0, 1], [2]], "rectangular"),
    ],
)
def test_rule_table_validation(fis: TSKFis, rules: object, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        TSKFis(fis.inputs, fis.output, rules)  # type: ignore[arg-type]


def test_system_and_output_validation(fis: TSKFis) -> None:
    with pytest.raises(ParameterError, match="and_method"):
        TSKFis(fis.inputs, fis.output, fis.rules, "max")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="pair"):
        TSKFis(fis.inputs[:1], fis.output, fis.rules)  # type: ignore[arg-type]
    cases: list[tuple[object, Array | None]] = [
        (np.zeros(4), None),
        ([0, 0, np.nan, 0, 0], None),
        (np.zeros(5), np.zeros((5, 3))),
    ]
    for constants, slopes in cases:
        with pytest.raises(ParameterError, match="shape"):
            TSKOutput("u", THESIS_TERM_NAMES, np.asarray(constants, dtype=float), slopes)


# --- evaluation: inputs, shapes, broadcasting --------------------------------------------------


@pytest.mark.parametrize("path", ["fast", "general"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_inputs_raise(fis: TSKFis, path: EvalPath, bad: float) -> None:
    x = np.zeros((4, 3))
    x[2, 1] = bad
    with pytest.raises(StateError, match="non-finite"):
        fis.evaluate(x, 0.0, path=path)
    with pytest.raises(StateError, match="non-finite"):
        fis.evaluate(np.zeros(3), np.full(3, bad), path=path)
    with pytest.raises(StateError):
        fis.rule_firing(bad, 0.0)


def test_bad_shapes_and_types_raise(fis: TSKFis) -> None:
    with pytest.raises(StateError, match="broadcast"):
        fis.evaluate(np.zeros(3), np.zeros(4))
    with pytest.raises(StateError):
        fis.evaluate("a", 0.0)
    with pytest.raises(ParameterError, match="path"):
        fis.evaluate(0.0, 0.0, path="slow")  # type: ignore[call-overload]


def test_huge_finite_inputs_are_clipped_not_rejected(fis: TSKFis) -> None:
    big = np.array([1e308, -1e308, 1e200])
    np.testing.assert_array_equal(fis.evaluate(big, 0.0), fis.evaluate(np.clip(big, -90, 90), 0.0))
    # the array kernels (more than a few points), with and without a sum that would overflow
    overflowing, huge = [1e308, 1e308, -1e308, 1e200, 5.0, -3.0], [1e200, 5.0, -3.0, 2.0, -1e150]
    for big in (np.array(overflowing), np.array(huge)):
        for path in ("fast", "general"):
            clipped = np.clip(big, -90, 90)
            np.testing.assert_array_equal(
                fis.evaluate(big, big[::-1], path=path), fis.evaluate(clipped, clipped[::-1], path=path)
            )


def test_output_shapes(fis: TSKFis) -> None:
    u = fis.evaluate(10.0, -5.0)
    assert isinstance(u, np.float64)
    assert isinstance(fis.evaluate(np.array(10.0), np.array(-5.0)), np.float64)
    assert fis.evaluate(np.zeros(3), 1.0).shape == (3,)
    assert fis.evaluate(np.zeros((7, 3)), np.zeros((7, 3))).shape == (7, 3)
    assert fis.evaluate(np.zeros(3), np.zeros((7, 1))).shape == (7, 3)
    assert fis.evaluate(np.zeros((0, 3)), 0.0).shape == (0, 3)
    assert fis.rule_firing(np.zeros((7, 3)), 0.0).shape == (7, 3, 5, 5)


@pytest.mark.parametrize("path", ["fast", "general"])
def test_batch_equals_stacked_single_calls(fis: TSKFis, path: EvalPath) -> None:
    e, de = points(1, 3 * 400)
    e, de = e.reshape(400, 3), de.reshape(400, 3)
    batch = fis.evaluate(e, de, path=path)
    single = np.array(
        [
            [fis.evaluate(float(a), float(b), path=path) for a, b in zip(r1, r2, strict=True)]
            for r1, r2 in zip(e, de, strict=True)
        ]
    )
    np.testing.assert_allclose(batch, single, rtol=0, atol=1e-16)
    rows = np.stack([fis.evaluate(r1, r2, path=path) for r1, r2 in zip(e, de, strict=True)])
    np.testing.assert_allclose(batch, rows, rtol=0, atol=1e-16)


def test_broadcasting_and_blocks(fis: TSKFis) -> None:
    e, de = points(2, 3 * 5000)  # 15000 points: more than one block of the fast path
    e, de = e.reshape(5000, 3), de.reshape(5000, 3)
    full = fis.evaluate(e, de)
    np.testing.assert_array_equal(full[1234], fis.evaluate(e[1234], de[1234]))
    np.testing.assert_array_equal(fis.evaluate(e, 12.5), fis.evaluate(e, np.full_like(e, 12.5)))
    np.testing.assert_array_equal(
        fis.evaluate(e[:, :1], de[0]), fis.evaluate(np.repeat(e[:, :1], 3, 1), np.tile(de[0], (5000, 1)))
    )
    np.testing.assert_array_equal(fis.evaluate(e.T, de.T), full.T)  # non-contiguous inputs


# --- firing strengths ------------------------------------------------------------------------


@pytest.mark.parametrize("and_method", ["min", "product"])
def test_firing_strengths_sum_to_one_and_reproduce_evaluate(and_method: AndMethod) -> None:
    fis = thesis_fis(and_method)
    e, de = points(3, 2000)
    w = fis.rule_firing(e, de)
    assert w.shape == (2000, 5, 5)
    assert (w >= 0).all()
    np.testing.assert_allclose(w.sum(axis=(-2, -1)), 1.0, rtol=0, atol=1e-15)
    z = np.asarray(THESIS_OUTPUT_CONSTANTS)[fis.rules]
    np.testing.assert_allclose((w * z).sum(axis=(-2, -1)), fis.evaluate(e, de), rtol=0, atol=1e-16)
    assert (np.count_nonzero(w, axis=(-2, -1)) <= 4).all()  # Ruspini: at most 2 x 2 rules fire


# --- the thesis controller -------------------------------------------------------------------


def test_rule_base_is_table_3_1_and_appendix_b2(fis: TSKFis) -> None:
    table = np.array([[LABEL[w] for w in row.split()] for row in TABLE_3_1.strip().splitlines()])
    np.testing.assert_array_equal(fis.rules, table)
    triples = [t.split() for t in APPENDIX_B2.replace("\n", " ").split(",")]
    assert len(triples) == 25
    for e, de, out in triples:
        assert fis.rules[LABEL[e], LABEL[de]] == LABEL[out]
    assert fis.inputs[0].term_names == fis.inputs[1].term_names == fis.output.term_names == THESIS_TERM_NAMES


def test_thesis_values(fis: TSKFis) -> None:
    for path in ("fast", "general"):
        assert fis.evaluate(0.0, 0.0, path=path) == 0.0
        assert fis.evaluate(45.0, 0.0, path=path) == 0.0431  # §3.3.6.2: PS alone fires
        assert fis.evaluate(90.0, 90.0, path=path) == 0.0862
    e, de = points(4, 1000, half=90.0)
    outside = np.sign(e) * (90.0 + np.abs(e) * 1e3)  # the locked range: same as at +-90
    np.testing.assert_array_equal(fis.evaluate(outside, de), fis.evaluate(np.sign(e) * 90.0, de))


@pytest.mark.parametrize("and_method", ["min", "product"])
def test_thesis_fis_is_odd_symmetric(and_method: AndMethod) -> None:
    fis = thesis_fis(and_method)
    e, de = points(5, 20000)
    for path in ("fast", "general"):
        u = fis.evaluate(e, de, path=path)
        np.testing.assert_allclose(fis.evaluate(-e, -de, path=path), -u, rtol=0, atol=1e-15)


@pytest.mark.parametrize("and_method", ["min", "product"])
def test_thesis_fis_is_monotone_in_each_input(and_method: AndMethod) -> None:
    fis = thesis_fis(and_method)
    rng = np.random.default_rng(6)
    line = np.linspace(-120.0, 120.0, 2401)
    for fixed in rng.uniform(-120, 120, 40):
        assert (np.diff(fis.evaluate(line, fixed)) >= -1e-15).all()
        assert (np.diff(fis.evaluate(fixed, line)) >= -1e-15).all()


def test_product_and_is_bilinear_interpolation_of_the_constant_table() -> None:
    """Independent check: Ruspini triangles + product AND + constants = bilinear interpolation."""
    rng = np.random.default_rng(8)
    k1, k2 = [-2.0, -0.5, 0.0, 3.0], [1.0, 2.0, 2.5, 4.0, 6.0]
    table = rng.normal(size=(4, 5))
    names = tuple(f"o{k}" for k in range(20))
    fis = TSKFis(
        (ruspini_input("a", k1, -2.0, 3.0), ruspini_input("b", k2, 1.0, 6.0)),
        TSKOutput("u", names, table.ravel()),
        np.arange(20).reshape(4, 5),
        "product",
    )
    x1, x2 = rng.uniform(-3, 4, 5000), rng.uniform(0, 7, 5000)
    c1, c2 = np.clip(x1, -2, 3), np.clip(x2, 1, 6)
    i = np.clip(np.searchsorted(k1, c1, side="right") - 1, 0, 2)
    j = np.clip(np.searchsorted(k2, c2, side="right") - 1, 0, 3)
    t = (c1 - np.take(k1, i)) / (np.take(k1, i + 1) - np.take(k1, i))
    s = (c2 - np.take(k2, j)) / (np.take(k2, j + 1) - np.take(k2, j))
    expected = (1 - t) * (1 - s) * table[i, j] + (1 - t) * s * table[i, j + 1]
    expected += t * (1 - s) * table[i + 1, j] + t * s * table[i + 1, j + 1]
    for path in ("fast", "general"):
        np.testing.assert_allclose(fis.evaluate(x1, x2, path=path), expected, rtol=0, atol=1e-13)


@pytest.mark.parametrize(("and_method", "expected"), [("product", 0.625), ("min", 17 / 24)])
def test_first_order_hand_computed(and_method: AndMethod, expected: float) -> None:
    """mu1(0.25) = (0.75, 0.25), mu2(0.5) = (0.5, 0.5); z = x1, x2, 1, x1 + x2 + 1."""
    inp = ruspini_input("a", [0.0, 1.0], 0.0, 1.0)
    out = TSKOutput(
        "u",
        ("z0", "z1", "z2", "z3"),
        np.array([0.0, 0.0, 1, 1]),
        np.array([[1.0, 0], [0, 1], [0, 0], [1, 1]]),
    )
    fis = TSKFis((inp, dataclasses.replace(inp, name="b")), out, np.arange(4).reshape(2, 2), and_method)
    assert out.order == 1 and fis.has_fast_path
    for path in ("fast", "general"):
        assert fis.evaluate(0.25, 0.5, path=path) == pytest.approx(expected, rel=1e-15)
        # x1 = 3 is locked to 1: only z2, z3 fire (w = 0.5 each): u = (1 + 2.5) / 2
        assert fis.evaluate(3.0, 0.5, path=path) == pytest.approx(1.75, rel=1e-15)


# --- fast path == general path ---------------------------------------------------------------


def breakpoint_points(fis: TSKFis, seed: int) -> tuple[Array, Array]:
    (lo1, hi1), (lo2, hi2) = (v.universe for v in fis.inputs)
    k1, k2 = (np.unique([e for t in v.terms for e in t.edges if np.isfinite(e)]) for v in fis.inputs)  # type: ignore[union-attr]
    g1, g2 = np.meshgrid(np.r_[k1, lo1, hi1], np.r_[k2, lo2, hi2])
    rng = np.random.default_rng(seed)
    inside = rng.uniform((lo1, lo2), (hi1, hi2), (5000, 2))
    w1, w2 = hi1 - lo1, hi2 - lo2
    outside = rng.uniform((lo1 - w1, lo2 - w2), (hi1 + w1, hi2 + w2), (5000, 2))
    mixed = np.column_stack((rng.choice(k1, 2000), rng.uniform(lo2 - w2, hi2 + w2, 2000)))
    x = np.concatenate((np.column_stack((g1.ravel(), g2.ravel())), inside, outside, mixed))
    return x[:, 0], x[:, 1]


def knots_inside_universe() -> TSKFis:
    """First/last knots at -80 and 70 inside [-90, 90]: the shoulders cover the margins."""
    fis = thesis_fis()
    inner = ruspini_input("i", [-80.0, -45.0, 0.0, 45.0, 70.0], -90.0, 90.0)
    return TSKFis(
        (fis.inputs[0], dataclasses.replace(inner, term_names=THESIS_TERM_NAMES)), fis.output, fis.rules
    )


@pytest.mark.parametrize(
    "make",
    [
        lambda: thesis_fis("min"),
        lambda: thesis_fis("product"),
        uneven_first_order,
        lambda: uneven_first_order("product"),
        knots_inside_universe,
    ],
    ids=[
        "thesis-min",
        "thesis-product",
        "uneven-first-order-min",
        "uneven-first-order-product",
        "inner-knots",
    ],
)
def test_fast_path_equals_general_path(make: object) -> None:
    fis: TSKFis = make()  # type: ignore[operator]
    assert fis.has_fast_path
    x1, x2 = breakpoint_points(fis, 9)
    fast, general = fis.evaluate(x1, x2, path="fast"), fis.evaluate(x1, x2, path="general")
    scale = np.abs(general).max()
    np.testing.assert_allclose(fast, general, rtol=0, atol=1e-12 * scale)
    np.testing.assert_array_equal(fis.evaluate(x1, x2), fast)  # "auto" picks the fast path
    # up to _POINTWISE points, "auto" evaluates point by point in Python floats: same values
    points = np.array([fis.evaluate(a, b) for a, b in zip(x1[:3000], x2[:3000], strict=True)])
    np.testing.assert_allclose(points, fast[:3000], rtol=0, atol=1e-12 * scale)
    rows = zip(x1[:3000].reshape(-1, 3), x2[:3000].reshape(-1, 3), strict=True)
    triples = np.stack([fis.evaluate(a, b) for a, b in rows])  # one robot's 3 joints per call
    np.testing.assert_allclose(triples.reshape(-1), fast[:3000], rtol=0, atol=1e-12 * scale)
    point = fis.point  # the public one-point function is the same arithmetic as "auto" above
    assert point is not None
    floats = np.array([point(a, b) for a, b in zip(x1[:3000].tolist(), x2[:3000].tolist(), strict=True)])
    np.testing.assert_array_equal(floats, points)


def test_fast_path_detection() -> None:
    fis = thesis_fis()
    gauss = FuzzyInput(
        "g", (-90.0, 90.0), tuple(Gaussian(m, 20.0) for m in (-90, -45, 0, 45, 90)), THESIS_TERM_NAMES
    )
    wide = FuzzyInput(
        "w",
        (-90.0, 90.0),
        tuple(Triangle(m - 60, m, m + 60) for m in (-90, -45, 0, 45, 90)),
        THESIS_TERM_NAMES,
    )
    for other in (gauss, wide):
        mixed = TSKFis((fis.inputs[0], other), fis.output, fis.rules)
        assert not mixed.has_fast_path and mixed.point is None
        with pytest.raises(ParameterError, match="unavailable"):
            mixed.evaluate(0.0, 0.0, path="fast")
        e, de = points(10, 100)
        np.testing.assert_array_equal(mixed.evaluate(e, de), mixed.evaluate(e, de, path="general"))
    lo_beyond = ruspini_input("o", [-100.0, -45.0, 0.0, 45.0, 90.0], -90.0, 90.0)  # a knot outside
    assert not TSKFis((fis.inputs[0], lo_beyond), fis.output, fis.rules).has_fast_path


@pytest.mark.parametrize("and_method", ["min", "product"])
def test_general_path_with_mixed_families_matches_the_definition(and_method: AndMethod) -> None:
    """Shoulders and Gaussians in one variable; expected value from the terms' own __call__."""
    terms: tuple[MembershipFunction, ...] = (
        Trapezoid.left_shoulder(-1.0, 0.0),
        Gaussian(0.0, 0.4),
        Triangle(0.0, 1.0, 2.0),
        Trapezoid.right_shoulder(1.0, 2.5),
    )
    inp = FuzzyInput("x", (-1.5, 3.0), terms, ("a", "b", "c", "d"))
    rng = np.random.default_rng(12)
    out = TSKOutput("u", tuple(f"o{k}" for k in range(16)), rng.normal(size=16), rng.normal(size=(16, 2)))
    fis = TSKFis((inp, dataclasses.replace(inp, name="y")), out, np.arange(16).reshape(4, 4), and_method)
    assert not fis.has_fast_path
    x1, x2 = rng.uniform(-3, 5, 3000), rng.uniform(-3, 5, 3000)
    c1, c2 = np.clip(x1, -1.5, 3.0), np.clip(x2, -1.5, 3.0)
    m1, m2 = np.array([t(c1) for t in terms]), np.array([t(c2) for t in terms])
    w = np.minimum(m1[:, None], m2[None]) if and_method == "min" else m1[:, None] * m2[None]
    coef = out.coefficients().reshape(4, 4, 3)
    z = coef[..., 0, None] * c1 + coef[..., 1, None] * c2 + coef[..., 2, None]
    expected = (w * z).sum(axis=(0, 1)) / w.sum(axis=(0, 1))
    np.testing.assert_allclose(fis.evaluate(x1, x2), expected, rtol=1e-13, atol=1e-14)


# --- notebook helpers and exports ------------------------------------------------------------


def test_control_surface(fis: TSKFis) -> None:
    X1, X2, U = fis.control_surface(31)
    assert X1.shape == X2.shape == U.shape == (31, 31)
    np.testing.assert_array_equal(X1[:, 0], np.linspace(-90, 90, 31))
    np.testing.assert_array_equal(X2[0], np.linspace(-90, 90, 31))
    np.testing.assert_array_equal(U, fis.evaluate(X1, X2))
    with pytest.raises(ParameterError):
        fis.control_surface(1)


def fis_numbers(line: str) -> list[float]:
    return [float(w) for w in re.search(r"\[(.*)\]", line).group(1).split()]  # type: ignore[union-attr]


def test_to_fis(fis: TSKFis) -> None:
    text = fis.to_fis()
    for line in (
        "Type='sugeno'",
        "NumInputs=2",
        "NumOutputs=1",
        "NumRules=25",
        "AndMethod='min'",
        "DefuzzMethod='wtaver'",
    ):
        assert line in text.splitlines()
    sections = re.findall(r"^\[(\w+)\]$", text, flags=re.M)
    assert sections == ["System", "Input1", "Input2", "Output1", "Rules"]
    rules = re.findall(r"^(\d+) (\d+), (\d+) \(1\) : 1$", text, flags=re.M)
    assert len(rules) == 25
    for i, j, k in rules:
        assert fis.rules[int(i) - 1, int(j) - 1] == int(k) - 1
    output = text.split("[Output1]")[1].split("[Rules]")[0]
    consts = [fis_numbers(line)[0] for line in output.splitlines() if ":'constant'," in line]
    assert consts == list(THESIS_OUTPUT_CONSTANTS)
    assert "MF1='NL':'trapmf',[-Inf -Inf -90.0 -45.0]" in text
    assert "MF5='PL':'trapmf',[45.0 90.0 Inf Inf]" in text
    assert "AndMethod='prod'" in thesis_fis("product").to_fis()


def test_exports_keep_full_precision() -> None:
    fis = uneven_first_order()
    coef = fis.output.coefficients()
    fis_lines = [line for line in fis.to_fis().splitlines() if ":'linear'," in line]
    np.testing.assert_array_equal([fis_numbers(line) for line in fis_lines], coef)  # exact
    fll_lines = [line.split()[3:] for line in fis.to_fll().splitlines() if " Linear " in line]
    np.testing.assert_array_equal(np.array(fll_lines, dtype=float), coef)
    gauss = FuzzyInput("g", (-1.0, 1.0), (Gaussian(-1.0, 1 / 3), Gaussian(1.0, 0.1 + 0.2)), ("lo", "hi"))
    other = TSKFis((gauss, gauss), fis.output, np.zeros((2, 2), dtype=int))
    assert f"MF1='lo':'gaussmf',[{1 / 3!r} -1.0]" in other.to_fis()
    assert f"term: hi Gaussian 1.0 {0.1 + 0.2!r}" in other.to_fll()


def test_to_fll_structure(fis: TSKFis) -> None:
    text = fis.to_fll()
    lines = text.splitlines()
    assert lines.count("  lock-range: true") == 2
    assert "  conjunction: Minimum" in lines
    assert "  defuzzifier: WeightedAverage TakagiSugeno" in lines
    assert "  term: NL Trapezoid -inf -inf -90.0 -45.0" in lines
    assert "  term: PS Constant 0.0431" in lines
    assert "  rule: if error is PS and d_error is ZE then position is PS" in lines
    assert sum(line.startswith("  rule: ") for line in lines) == 25
    assert "  conjunction: AlgebraicProduct" in thesis_fis("product").to_fll().splitlines()


def test_consequents_whose_sums_overflow_float64_are_refused() -> None:
    fis = thesis_fis()
    big = np.array([-1e308, -0.0431, 0.0, 1e308, 1e308])  # was RuntimeWarning "overflow in reduce" + inf
    with pytest.raises(
        ParameterError, match=r"consequents up to 1e\+308 .* summed over the 25 rules, overflow float64"
    ):
        TSKFis(fis.inputs, TSKOutput("u", THESIS_TERM_NAMES, big), fis.rules)
    slopes = np.full((5, 2), 1e308)  # p x1 overflows at x1 = 90 (silently inf on the point path)
    with pytest.raises(ParameterError, match=r"consequents up to inf .* keep that below 7\.19e\+306"):
        TSKFis(fis.inputs, TSKOutput("u", THESIS_TERM_NAMES, np.zeros(5), slopes), fis.rules)
    largest = TSKFis(fis.inputs, TSKOutput("u", THESIS_TERM_NAMES, np.full(5, 7e306)), fis.rules)
    assert largest.evaluate(np.linspace(-90, 90, 7), 0.0) == pytest.approx(7e306, rel=1e-12)


@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_narrow_smooth_terms_give_their_limit_without_warnings() -> None:
    # exp(-z²) and 1 / (1 + z^(2b)) overflow in between: the membership is 0, numpy used to warn
    assert Gaussian(0.0, 1e-300)(np.array([1.0, 0.0])).tolist() == [0.0, 1.0]
    assert Bell(0.0, 1.0, 1e300)(np.array([2.0, 0.5])).tolist() == [0.0, 1.0]
    assert Gaussian2(0.0, 1e-300, 1.0, 1e-300)(np.array([3.0, 0.5])).tolist() == [0.0, 1.0]


def test_a_universe_wider_than_float64_is_refused() -> None:
    with pytest.raises(
        ParameterError, match=r"universe \(-1e\+308, 1e\+308\) needs .* a finite width hi - lo"
    ):
        FuzzyInput("x", (-1e308, 1e308), (Triangle(-1e308, 0.0, 1e308),), ("a",))
