"""scara_pin.fuzzy.tsk against an independent engine: pyfuzzylite 7 loading our FLL export.

pyfuzzylite skips rules whose activation is below ``fuzzylite.lib.abs_tolerance`` (1e-5 by
default); with it set to 0 a correct engine agrees to rounding (~1e-16).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from scara_pin.fuzzy.tsk import AndMethod, FuzzyInput, Gaussian, TSKFis, TSKOutput, thesis_fis

if os.environ.get("CI") == "true":
    import fuzzylite as fl  # CI installs the test extra: a missing oracle must fail, not skip
else:
    fl = pytest.importorskip("fuzzylite")

Array = NDArray[np.float64]


@pytest.fixture
def exact_fuzzylite() -> Iterator[None]:
    saved = fl.lib.abs_tolerance
    fl.lib.abs_tolerance = 0.0
    yield
    fl.lib.abs_tolerance = saved


def fuzzylite_outputs(fis: TSKFis, x1: Array, x2: Array) -> Array:
    engine: Any = fl.FllImporter().from_string(fis.to_fll())
    in1, in2 = engine.input_variables
    out = engine.output_variables[0]
    u = np.empty(x1.size)
    for k, (a, b) in enumerate(zip(x1.tolist(), x2.tolist(), strict=True)):  # pyfuzzylite 7 is scalar
        in1.value, in2.value = a, b
        engine.process()
        u[k] = out.value
    return u


def first_order(and_method: AndMethod) -> TSKFis:
    base = thesis_fis(and_method)
    slopes = np.random.default_rng(11).normal(scale=1e-3, size=(5, 2))
    output = TSKOutput("position", base.output.term_names, np.asarray(base.output.constants), slopes)
    return TSKFis(base.inputs, output, base.rules, base.and_method)


def gaussian_terms(and_method: AndMethod) -> TSKFis:
    base = thesis_fis(and_method)
    terms = tuple(Gaussian(m, 22.5) for m in (-90.0, -45.0, 0.0, 45.0, 90.0))
    inputs = (
        FuzzyInput("error", (-90.0, 90.0), terms, base.output.term_names),
        FuzzyInput("d_error", (-90.0, 90.0), terms, base.output.term_names),
    )
    return TSKFis(inputs, base.output, base.rules, base.and_method)


VARIANTS = {"thesis": thesis_fis, "first-order": first_order, "gaussian": gaussian_terms}


@pytest.mark.usefixtures("exact_fuzzylite")
@pytest.mark.parametrize("and_method", ["min", "product"])
@pytest.mark.parametrize("variant", VARIANTS)
def test_agrees_with_fuzzylite(variant: str, and_method: AndMethod) -> None:
    fis = VARIANTS[variant](and_method)
    assert fis.has_fast_path == (variant != "gaussian")
    rng = np.random.default_rng(2024)
    x = np.concatenate((rng.uniform(-90, 90, (5000, 2)), rng.uniform(-200, 200, (5000, 2))))
    x[:25] = np.array(np.meshgrid(*[[-90.0, -45.0, 0.0, 45.0, 90.0]] * 2)).reshape(2, -1).T  # the peaks
    expected = fuzzylite_outputs(fis, x[:, 0], x[:, 1])
    assert np.isfinite(expected).all()
    for path in ("auto", "general"):
        np.testing.assert_allclose(fis.evaluate(x[:, 0], x[:, 1], path=path), expected, rtol=0, atol=1e-12)
