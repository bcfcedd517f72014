"""The symbolic derivation against Pinocchio, the closed form and its own identities."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp

from scara_pin import load_robot
from scara_pin.core.exceptions import LimitExceededError, ParameterError
from scara_pin.thesis import closed_form as cf
from scara_pin.thesis import symbolic as sy
from scara_pin.thesis.audit import thesis_derivation
from scara_pin.thesis.parameters import GENERIC_PARAMETERS
from scara_pin.thesis.validation import random_states

TOL = 1e-12


def thesis_values(p: Any = GENERIC_PARAMETERS) -> dict[str, float]:
    values = {k: float(getattr(p, k)) for k in ("l1", "l2", "d3_offset", "m1", "m2", "m3", "g0")}
    for i in range(3):
        values[f"N{i + 1}"] = p.gear_ratio[i]
        values[f"J{i + 1}"] = p.rotor_inertia[i]
        values[f"fv{i + 1}"] = p.viscous_friction[i]
        values[f"fc{i + 1}"] = p.coulomb_friction[i]
    return values


def pinocchio_terms(model: Any, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    g = pin.computeGeneralizedGravity(model, data, q)
    h = pin.rnea(model, data, q, v, np.zeros(model.nv)) - g
    return M, h, g


def test_trace_and_jacobian_formulas_agree_for_the_thesis_arm() -> None:
    d = thesis_derivation()
    assert (d.D - d.D_jacobian).applyfunc(sy.simplify) == sp.zeros(3, 3)
    el = d.euler_lagrange()
    assert (el - (d.D * sp.Matrix(d.qdd) + d.h + d.g)).applyfunc(sy.simplify) == sp.zeros(3, 1)


def test_thesis_arm_equals_pinocchio_at_random_states() -> None:
    """Chain 1: the shipped URDF generator and the URDF generated from the DH table."""
    d = thesis_derivation()
    values = thesis_values()
    robot = load_robot(params=GENERIC_PARAMETERS)
    q, v = random_states(GENERIC_PARAMETERS, 50, seed=11)
    a = np.random.default_rng(12).uniform(-2, 2, size=q.shape)
    tau = d.lambdify("tau")(q, v, a, **values)
    ref = robot.inverse_dynamics(q, v, a)  # RNEA with armature N²J, plus friction
    np.testing.assert_allclose(tau, ref, rtol=0, atol=TOL * np.abs(ref).max())
    D = d.lambdify(d.D + d.motor_inertia)(q, **values)
    np.testing.assert_allclose(D, robot.mass_matrix(q), rtol=0, atol=TOL)
    model = pin.buildModelFromXML(sy.urdf_from_chain(sy.thesis_chain(), values))
    model.gravity.linear = np.array([0.0, 0.0, -GENERIC_PARAMETERS.g0])
    fD, fh, fg, fT = (d.lambdify(x) for x in ("D", "h", "g", "transforms"))
    data = model.createData()
    for qk, vk in zip(q, v, strict=True):
        M, h, g = pinocchio_terms(model, qk, vk)
        np.testing.assert_allclose(fD(qk, **values), M, rtol=0, atol=TOL)
        np.testing.assert_allclose(fh(qk, vk, **values), h, rtol=0, atol=TOL)
        np.testing.assert_allclose(fg(qk, **values), g, rtol=0, atol=TOL)
        pin.forwardKinematics(model, data, qk)
        np.testing.assert_allclose(fT(qk, **values)[2], data.oMi[3].homogeneous, rtol=0, atol=TOL)


def test_thesis_arm_equals_the_corrected_closed_form() -> None:
    d = thesis_derivation()
    values = thesis_values()
    q, v = random_states(GENERIC_PARAMETERS, 200, seed=13)
    p = GENERIC_PARAMETERS
    np.testing.assert_allclose(d.lambdify("D")(q, **values), cf.link_mass_matrix(q, p), rtol=0, atol=TOL)
    np.testing.assert_allclose(d.lambdify("h")(q, v, **values), cf.coriolis_centrifugal(q, v, p), atol=TOL)
    np.testing.assert_allclose(d.lambdify("g")(q, **values), cf.gravity(q, p), rtol=0, atol=TOL)
    np.testing.assert_allclose(d.lambdify("friction")(q, v, **values), cf.friction(v, p), rtol=0, atol=TOL)
    np.testing.assert_allclose(d.lambdify("link_transforms")(q, **values), cf.link_transforms(q, p), atol=TOL)
    np.testing.assert_allclose(d.lambdify("transforms")(q, **values), cf.frame_transforms(q, p), atol=TOL)


def _general_link(i: int) -> sy.LinkInertia:
    m = sp.Symbol(f"m{i}", positive=True)
    com = [sp.Symbol(f"c{i}{a}", real=True) for a in "xyz"]
    inertia = sp.Matrix(3, 3, lambda r, c: sp.Symbol(f"I{i}{min(r, c)}{max(r, c)}", real=True))
    return sy.LinkInertia(m, com, inertia)


def _general_values(rng: np.random.Generator, n: int) -> dict[str, float]:
    values: dict[str, float] = {}
    for i in range(1, n + 1):
        values[f"m{i}"] = rng.uniform(0.5, 3.0)
        for a in "xyz":
            values[f"c{i}{a}"] = rng.uniform(-0.2, 0.2)
        A = rng.normal(size=(3, 3))
        inertia = 0.05 * (A @ A.T + np.eye(3))
        for r in range(3):
            for c in range(r, 3):
                values[f"I{i}{r}{c}"] = inertia[r, c]
    return values


L = {name: sp.Symbol(name, positive=True) for name in ("l1", "l2", "d1", "a2", "a3", "g0")}
CHAINS = {
    "planar-RR": sy.SerialChain(
        (sy.DHRow("revolute", a=L["l1"]), sy.DHRow("revolute", a=L["l2"])),
        (_general_link(1), _general_link(2)),
        gravity=(0, -L["g0"], 0),
    ),
    "spatial-RRR-standard": sy.SerialChain(
        (
            sy.DHRow("revolute", d=L["d1"], alpha=sp.pi / 2),
            sy.DHRow("revolute", a=L["a2"]),
            sy.DHRow("revolute", a=L["a3"], alpha=-sp.pi / 3),
        ),
        tuple(_general_link(i) for i in (1, 2, 3)),
    ),
    "spatial-RRP-modified": sy.SerialChain(
        (
            sy.DHRow("revolute", d=L["d1"]),
            sy.DHRow("revolute", alpha=sp.pi / 2, theta=sp.pi / 7),
            sy.DHRow("prismatic", a=L["a2"], alpha=-sp.pi / 2, d=L["a3"]),
        ),
        tuple(_general_link(i) for i in (1, 2, 3)),
        convention="modified",
    ),
}


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=[pytest.mark.slow] if "spatial" in n else []) for n in CHAINS]
)
def test_urdf_of_the_same_dh_table_equals_the_derivation_in_pinocchio(name: str) -> None:
    chain = CHAINS[name]
    rng = np.random.default_rng(21)
    values = _general_values(rng, chain.dof) | {"l1": 0.45, "l2": 0.3, "d1": 0.4, "a2": 0.5, "a3": 0.35}
    values["g0"] = 9.81
    d = sy.derive(chain, simplified=False)
    model = pin.buildModelFromXML(sy.urdf_from_chain(chain, values))
    model.gravity.linear = np.asarray(chain.gravity.subs(L["g0"], 9.81), dtype=float).ravel()
    fD, fh, fg, fT = (d.lambdify(x) for x in ("D", "h", "g", "transforms"))
    data = model.createData()
    worst = 0.0
    for _ in range(25):
        q, v = rng.uniform(-3, 3, chain.dof), rng.uniform(-2, 2, chain.dof)
        M, h, g = pinocchio_terms(model, q, v)
        pin.forwardKinematics(model, data, q)
        tip = data.oMi[chain.dof].homogeneous
        if chain.convention == "standard":
            last = chain.rows[-1]
            a_n = float(last.a.xreplace({s: values[s.name] for s in last.a.free_symbols}))
            tip = tip @ np.asarray(sy.dh_matrix(0, 0, a_n, last.alpha), dtype=float)
        worst = max(
            worst,
            np.abs(fD(q, **values) - M).max(),
            np.abs(fh(q, v, **values) - h).max(),
            np.abs(fg(q, **values) - g).max(),
            np.abs(fT(q, **values)[-1] - tip).max(),
        )
    assert worst <= TOL, worst


def test_pseudo_inertia_is_the_integral_of_r_r_transpose() -> None:
    """Eqs. (2.36)-(2.38): a uniform box off the origin, integrated exactly."""
    x, y, z = sp.symbols("x y z", real=True)
    rho, (x0, y0, z0), (wx, wy, wz) = sp.Rational(3), (sp.Rational(1, 5), -sp.Rational(1, 3), 1), (1, 2, 3)
    box = ((x, x0, x0 + wx), (y, y0, y0 + wy), (z, z0, z0 + wz))
    r = sp.Matrix([x, y, z, 1])
    J = (r * r.T).applyfunc(lambda e: sp.integrate(rho * e, *box))
    m = J[3, 3]
    com = sp.Matrix(J[:3, 3]) / m
    origin = sp.Matrix(
        [
            [sp.integrate(rho * (y**2 + z**2), *box), -J[0, 1], -J[0, 2]],
            [-J[0, 1], sp.integrate(rho * (x**2 + z**2), *box), -J[1, 2]],
            [-J[0, 2], -J[1, 2], sp.integrate(rho * (x**2 + y**2), *box)],
        ]
    )
    about_com = origin - m * ((com.T * com)[0, 0] * sp.eye(3) - com * com.T)
    assert sp.simplify(sy.LinkInertia(m, com, about_com).pseudo_inertia - J) == sp.zeros(4, 4)


def test_compare_names_the_hiding_equalities() -> None:
    a, b, c = sp.symbols("a1 a2 c", positive=True)
    t = sp.Symbol("q1", real=True)
    report = sy.compare(sp.Matrix([[a * sp.cos(t), b], [c, 0]]), sp.Matrix([[b * sp.cos(t), b], [c, 1]]))
    assert report.differing == ((1, 1), (2, 2))
    assert report[1, 1].hidden_when == ("a1 = a2",)
    assert report[2, 2].hidden_when == ()
    assert "a1 = a2" in report.markdown()
    assert report.to_dict()["differing"][0]["hidden_when"] == ["a1 = a2"]
    assert sy.compare(a * c, c * b)[()].hidden_when == ("a1 = a2",)  # c = a1: different kinds, not tried
    x = sp.Symbol("x", real=True)  # may be zero
    assert sy.compare(x * sp.cos(t), 0)[()].hidden_when == ("x = 0",)
    n = sp.Symbol("N", positive=True)
    assert sy.compare(n**2 * a, a, ones=[n])[()].hidden_when == ("N = 1",)
    with pytest.raises(ParameterError, match="same shape"):
        sy.compare(sp.Matrix([1, 2]), sp.Matrix([1]))


def test_simplify_folds_angle_sums_and_is_zero_is_exact() -> None:
    q1, q2 = sp.symbols("q1 q2", real=True)
    e = sp.cos(q1) * sp.cos(q2) - sp.sin(q1) * sp.sin(q2)
    assert sy.simplify(e) == sp.cos(q1 + q2)
    assert sy.simplify(sp.Matrix([[e, 2 * e]])) == sp.Matrix([[sp.cos(q1 + q2), 2 * sp.cos(q1 + q2)]])
    assert sy.is_zero(sp.sin(q1) ** 2 + sp.cos(q1) ** 2 - 1)
    assert not sy.is_zero(sp.sin(q1) ** 2 - sp.cos(q1) ** 2)


def test_lambdify_is_vectorised_and_checks_its_inputs() -> None:
    d = thesis_derivation()
    values = thesis_values()
    fD = d.lambdify("D")
    q = np.random.default_rng(3).uniform(-1, 1, size=(4, 5, 3))
    out = fD(q, **values)
    assert out.shape == (4, 5, 3, 3)
    np.testing.assert_allclose(out[2, 3], fD(q[2, 3], **values), rtol=0, atol=0)
    assert d.lambdify("potential")(q, **values).shape == (4, 5)
    with pytest.raises(ParameterError, match="missing parameter"):
        fD(q)
    with pytest.raises(ParameterError, match="shape"):
        fD(np.zeros(2), **values)


def test_exports() -> None:
    d = thesis_derivation()
    tex = sy.to_latex(d.U[1, 1], "U_{11}")
    assert tex.startswith("U_{11} = \\left[") and "\\sin{\\left(q_{1} \\right)}" in tex
    md = sy.to_markdown(d.D, "D(q)")
    assert md.startswith("**D(q)**") and md.count("\n| **") == 3


def test_bad_input_raises_typed_errors() -> None:
    with pytest.raises(ParameterError, match="revolute"):
        sy.DHRow("spherical")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="symmetric"):
        sy.LinkInertia(1, (0, 0, 0), ((1, 2, 0), (0, 1, 0), (0, 0, 1)))
    with pytest.raises(ParameterError, match="one LinkInertia per DHRow"):
        sy.SerialChain((sy.DHRow("revolute"),), ())
    with pytest.raises(ParameterError, match="needs values"):
        sy.urdf_from_chain(sy.thesis_chain(), {})


def test_missing_sympy_is_a_clear_typed_error() -> None:
    """Without SymPy (blocked in a fresh interpreter) the import says how to install it."""
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['sympy'] = None\n"
        "import scara_pin\n"
        "from scara_pin.core.exceptions import MissingDependencyError\n"
        "try:\n    import scara_pin.thesis.symbolic\nexcept MissingDependencyError as e:\n    print(e)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert "pip install 'scara-pin[symbolic]'" in out.stdout


def test_text_is_parsed_never_evaluated(tmp_path: Any) -> None:
    """sympify runs text through eval: every public entry point reads it with parse instead."""
    marker = tmp_path / "pwned"
    payload = f"__import__('os').system('touch {marker}')"
    x = sp.Symbol("x")
    calls: list[Callable[[], object]] = [
        lambda: sy.DHRow("revolute", theta=payload),
        lambda: sy.LinkInertia(payload),
        lambda: sy.LinkInertia(1, com=[payload, 0, 0]),
        lambda: sy.LinkInertia(1, com=np.array([payload, "0", "0"])),
        lambda: sy.compare(payload, 0),
        lambda: sy.compare([[payload]], [[0]]),
        lambda: sy.compare(x, x, substitutions={payload: 1}),
        lambda: sy.is_zero(payload),
        lambda: sy.simplify(payload),
        lambda: sy.to_latex(payload),
        lambda: sy.to_markdown(payload),
        lambda: sy.parse("().__class__.__base__.__subclasses__()"),
    ]
    for call in calls:
        with pytest.raises(ParameterError, match="is not allowed"):
            call()
    assert not marker.exists()
    # what sympify would read as mathematics still reads the same
    assert sy.DHRow("revolute", a="l1/2").a == sp.Symbol("l1") / 2
    assert sy.parse("[[cos(q1), sqrt(2)*pi], [-x**2, atan2(1, x)]]")[0][1] == sp.sqrt(2) * sp.pi
    assert sy.compare("2*cos(x)**2 - 1", sp.cos(2 * x)).equal


def test_non_finite_and_wrong_type_inputs_raise_typed_errors() -> None:
    for bad in (float("nan"), float("inf"), sp.nan, sp.zoo, "1e400"):
        with pytest.raises(ParameterError, match="finite"):
            sy.DHRow("revolute", a=bad)
    for bad in (None, True, [1, 2], {1: 2}, sp.eye(2)):
        with pytest.raises(ParameterError, match=r"number or a (scalar )?SymPy expression"):
            sy.DHRow("revolute", d=bad)
    for bad in (None, {1: 2}, sp.Eq(sp.Symbol("x"), 1)):
        with pytest.raises(ParameterError, match=r"number or a (scalar )?SymPy expression"):
            sy.compare(bad, 0)
    with pytest.raises(ParameterError, match="finite"):
        sy.LinkInertia(1, inertia=np.full((3, 3), np.nan))
    with pytest.raises(ParameterError, match="rectangular"):
        sy.LinkInertia(1, com=[[1], [1, 2]])
    with pytest.raises(ParameterError, match="a matrix or a"):
        sy.SerialChain([sy.DHRow("revolute")], [sy.LinkInertia(1)], gravity=5)
    with pytest.raises(ParameterError, match="list or tuple of DHRow"):
        sy.SerialChain("ab", [sy.LinkInertia(1), sy.LinkInertia(1)])  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="needs 1 entries"):
        sy.SerialChain([sy.DHRow("revolute")], [sy.LinkInertia(1)], gear_ratio=5)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="needs a SerialChain"):
        sy.derive("chain")  # type: ignore[arg-type]
    d = sy.derive(sy.SerialChain([sy.DHRow("revolute", a=1)], [sy.LinkInertia(1)]))
    with pytest.raises(ParameterError, match="1 <= j <= 1"):
        d.premultiplier(5)
    with pytest.raises(ParameterError, match="unknown quantity 'euler_lagrange'"):
        d.lambdify("euler_lagrange")
    f = d.lambdify(d.tau)
    with pytest.raises(ParameterError, match="finite"):
        f([np.nan], g0=9.8)
    with pytest.raises(ParameterError, match=r"finite real numbers, got \{'g0': 'x'\}"):
        f([0.1], g0="x")
    with pytest.raises(ParameterError, match=r"qd must have shape"):
        f([0.1], qd=[1.0, 2.0], g0=9.8)


def test_enormous_inputs_are_refused_in_milliseconds() -> None:
    import time

    x, y, z = sp.symbols("x y z")
    start = time.perf_counter()
    cases: list[tuple[Callable[[], object], str]] = [
        (lambda: sy.parse("10**100000000"), "expression_chars"),
        (lambda: sy.parse("x" * 200_000), "expression_chars"),
        (lambda: sy.parse("(x+y+z+w)**300"), "expression_terms"),
        (lambda: sy.simplify(sp.sin(sum(sp.symbols("b1:30")))), "expression_terms"),
        (lambda: sy.compare((x + y + z) ** 40, 0), "expression_terms"),  # took 2 min
        (lambda: sy.compare(sum(sp.symbols("a1:60")), 0), "hiding_checks"),
        (lambda: sy.SerialChain([sy.DHRow("revolute")] * 10**6, [sy.LinkInertia(1)] * 10**6), "chain_joints"),
    ]
    for call, limit in cases:
        with pytest.raises(LimitExceededError, match=f"limit {limit}"):
            call()
    assert time.perf_counter() - start < 10.0


def test_urdf_from_chain_refuses_bad_values_and_names() -> None:
    a = sp.Symbol("a")
    chain = sy.SerialChain([sy.DHRow("revolute", a=a)], [sy.LinkInertia(1)])
    bad_values: list[dict[str, Any]] = [{"a": float("nan")}, {"a": "1"}, {"a": True}]
    for values in bad_values:
        with pytest.raises(ParameterError, match="finite real numbers"):
            sy.urdf_from_chain(chain, values)
    with pytest.raises(ParameterError, match="not finite at these values"):
        sy.urdf_from_chain(sy.SerialChain([sy.DHRow("revolute", a=1 / a)], [sy.LinkInertia(1)]), {"a": 0.0})
    with pytest.raises(ParameterError, match="robot name"):
        sy.urdf_from_chain(chain, {"a": 1.0}, name='x"><evil/>')
    assert '<robot name="arm-1">' in sy.urdf_from_chain(chain, {"a": 1.0}, name="arm-1")
