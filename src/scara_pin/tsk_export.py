"""Export of a :class:`~scara_pin.tsk.TSKFis` to fuzzylite (FLL) and MATLAB (.fis) text.

Numbers are written with ``repr`` (full precision); shoulders as infinities. The FLL engine is
set up so that fuzzylite evaluates exactly like :meth:`TSKFis.evaluate` (checked against
pyfuzzylite in the tests).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .fuzzy_sets import Bell, Gaussian, Gaussian2, MembershipFunction, Triangle

if TYPE_CHECKING:
    from .tsk import TSKFis

__all__ = ["to_fis", "to_fll"]


def _output_range(fis: TSKFis) -> tuple[float, float]:
    """Range of the consequents over the corners of the input universes."""
    corners = np.array(np.meshgrid(*(v.universe for v in fis.inputs))).reshape(2, 4)
    z = fis.output.coefficients() @ np.vstack((corners, np.ones(4)))
    return float(z.min()), float(z.max())


def to_fll(fis: TSKFis) -> str:
    """FuzzyLite Language text that fuzzylite evaluates exactly like :meth:`TSKFis.evaluate`.

    Inputs lock their range; conjunction Minimum or AlgebraicProduct; no implication, no
    aggregation (every rule adds ``w_r z_r``); ``WeightedAverage TakagiSugeno`` (or
    ``WeightedSum`` for ``wtsum``); rule weights other than 1 as ``with w``.
    Numbers use ``repr`` (full precision, ``inf``/``-inf`` for shoulders).
    """
    lines = [f"Engine: {fis.name}"]
    for v in fis.inputs:
        lo, hi = v.universe
        lines += [f"InputVariable: {v.name}", "  enabled: true", f"  range: {_fll(lo, hi)}"]
        lines.append("  lock-range: true")
        for term_name, t in zip(v.term_names, v.terms, strict=True):
            kind, params = _term_params(t)
            lines.append(f"  term: {term_name} {kind} {_fll(*params)}")
    lo, hi = _output_range(fis)
    lines.append(
        f"OutputVariable: {fis.output.name}\n  enabled: true\n  range: {_fll(lo, hi)}\n"
        "  lock-range: false\n  aggregation: none\n"
        f"  defuzzifier: {_FLL_DEFUZZIFIERS[fis.defuzzifier]} TakagiSugeno\n  default: nan\n"
        "  lock-previous: false"
    )
    for term_name, (p, q, r) in zip(fis.output.term_names, fis.output.coefficients(), strict=True):
        term = f"Constant {_fll(r)}" if fis.output.order == 0 else f"Linear {_fll(p, q, r)}"
        lines.append(f"  term: {term_name} {term}")
    conjunction = "Minimum" if fis.and_method == "min" else "AlgebraicProduct"
    lines.append(
        f"RuleBlock: rules\n  enabled: true\n  conjunction: {conjunction}\n"
        "  disjunction: none\n  implication: none\n  activation: General"
    )
    (v1, v2), out = fis.inputs, fis.output
    weights = np.ones(fis.rules.shape) if fis.rule_weights is None else fis.rule_weights
    lines += [
        f"  rule: if {v1.name} is {v1.term_names[i]} and {v2.name} is {v2.term_names[j]} "
        f"then {out.name} is {out.term_names[k]}"
        + ("" if weights[i, j] == 1.0 else f" with {_fll(weights[i, j])}")
        for (i, j), k in np.ndenumerate(fis.rules)
    ]
    return "\n".join(lines) + "\n"


def to_fis(fis: TSKFis) -> str:
    """MATLAB Fuzzy Logic Toolbox ``.fis`` text (``Type='sugeno'``, ``'wtaver'``).

    Numbers use ``repr`` (full precision), shoulders ``-Inf``/``Inf``. MATLAB does not
    lock the input range: clip the inputs to ``Range`` to reproduce :meth:`TSKFis.evaluate`.
    """
    and_or = ("min", "max") if fis.and_method == "min" else ("prod", "probor")
    lines = [
        f"[System]\nName='{fis.name}'\nType='sugeno'\nVersion=2.0\nNumInputs=2\n"
        f"NumOutputs=1\nNumRules={fis.rules.size}\nAndMethod='{and_or[0]}'\n"
        f"OrMethod='{and_or[1]}'\nImpMethod='prod'\nAggMethod='sum'\nDefuzzMethod='{fis.defuzzifier}'"
    ]
    for k, v in enumerate(fis.inputs, start=1):
        lines.append(f"\n[Input{k}]\nName='{v.name}'\nRange={_mat(v.universe)}")
        lines.append(f"NumMFs={len(v.terms)}")
        for m, (term_name, t) in enumerate(zip(v.term_names, v.terms, strict=True), start=1):
            kind, params = _matlab_params(t)
            lines.append(f"MF{m}='{term_name}':'{kind}',{_mat(params)}")
    out = fis.output
    lines.append(f"\n[Output1]\nName='{out.name}'\nRange={_mat(_output_range(fis))}")
    lines.append(f"NumMFs={len(out.term_names)}")
    for m, (term_name, pqr) in enumerate(zip(out.term_names, out.coefficients(), strict=True), 1):
        kind, params = ("constant", pqr[2:]) if out.order == 0 else ("linear", pqr)
        lines.append(f"MF{m}='{term_name}':'{kind}',{_mat(tuple(params))}")
    lines.append("\n[Rules]")
    weights = np.ones(fis.rules.shape) if fis.rule_weights is None else fis.rule_weights
    lines += [
        f"{i + 1} {j + 1}, {k + 1} ({'1' if weights[i, j] == 1.0 else _mat_number(weights[i, j])}) : 1"
        for (i, j), k in np.ndenumerate(fis.rules)
    ]
    return "\n".join(lines) + "\n"


_FLL_DEFUZZIFIERS = {"wtaver": "WeightedAverage", "wtsum": "WeightedSum"}


def _term_params(t: MembershipFunction) -> tuple[str, tuple[float, ...]]:
    """Term kind and parameters in fuzzylite's order."""
    if isinstance(t, Gaussian):
        return "Gaussian", (t.mean, t.sigma)
    if isinstance(t, Gaussian2):
        return "GaussianProduct", (t.mean_a, t.sigma_a, t.mean_b, t.sigma_b)
    if isinstance(t, Bell):
        return "Bell", (t.center, t.width, t.slope)
    return ("Triangle", (t.a, t.b, t.c)) if isinstance(t, Triangle) else ("Trapezoid", t.edges)


def _matlab_params(t: MembershipFunction) -> tuple[str, tuple[float, ...]]:
    """MATLAB MF type and parameters (gaussmf [sigma c], gauss2mf [s1 c1 s2 c2], gbellmf [a b c])."""
    if isinstance(t, Gaussian):
        return "gaussmf", (t.sigma, t.mean)
    if isinstance(t, Gaussian2):
        return "gauss2mf", (t.sigma_a, t.mean_a, t.sigma_b, t.mean_b)
    if isinstance(t, Bell):
        return "gbellmf", (t.width, t.slope, t.center)
    return ("trimf", (t.a, t.b, t.c)) if isinstance(t, Triangle) else ("trapmf", t.edges)


def _fll(*values: float) -> str:
    """Format numbers for FLL at full precision (``repr``; shoulders give ``inf``/``-inf``)."""
    return " ".join(repr(float(v)) for v in values)


def _mat(values: tuple[float, ...]) -> str:
    """Format a MATLAB row vector: full-precision numbers, ``Inf``/``-Inf``."""
    return "[" + " ".join(_mat_number(v) for v in values) + "]"


def _mat_number(v: float) -> str:
    """One MATLAB number at full precision, ``Inf``/``-Inf`` for infinities."""
    return repr(float(v)) if math.isfinite(v) else ("Inf" if v > 0 else "-Inf")
