from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from scara_pin import ERRATA, ScaraParameters, cross_check, load_robot
from scara_pin.thesis import closed_form as cf
from scara_pin.thesis.errata import EVIDENCE_Q, EVIDENCE_V, Erratum, errata_markdown, errata_summary_markdown
from scara_pin.thesis.parameters import GENERIC_PARAMETERS
from scara_pin.thesis.validation import QUANTITIES, closed_form_value

REPO = Path(__file__).resolve().parents[1]
NUMERIC = [e for e in ERRATA if e.kind == "numeric"]


def test_records_are_well_formed() -> None:
    ids = [e.id for e in ERRATA]
    assert len(ids) == len(set(ids)), "duplicate erratum ids"
    fields = {f.name for f in dataclasses.fields(ScaraParameters)}
    for e in ERRATA:
        assert e.printed and e.corrected and e.found_by and e.equation
        assert e.kind in ("numeric", "derivation", "notation", "symbolic")
        assert (e.error is None) == (e.kind == "notation"), e.id
        assert bool(e.checks) == (e.kind == "numeric"), e.id
        for fn, _ in e.checks:
            assert fn in (*QUANTITIES, "friction"), (e.id, fn)
        for a, b in e.hidden_when:
            assert {a, b} <= fields


def _evidence(e: Erratum) -> float:
    robot = load_robot(params=GENERIC_PARAMETERS)
    q, v = np.array([EVIDENCE_Q]), np.array([EVIDENCE_V])
    worst = 0.0
    for fn, idx in e.checks:
        if fn == "friction":
            pr, co = (
                cf.friction(v, GENERIC_PARAMETERS, printed=True),
                cf.friction(v, GENERIC_PARAMETERS),
            )
        else:
            pr = closed_form_value(robot, fn, q, v, printed=True)
            co = closed_form_value(robot, fn, q, v, printed=False)
        worst = max(worst, float(abs(pr[0][idx] - co[0][idx])))
    return worst


@pytest.mark.parametrize("erratum", NUMERIC, ids=[e.id for e in NUMERIC])
def test_stated_size_is_reproduced_at_the_evidence_state(erratum: Erratum) -> None:
    assert erratum.error is not None and erratum.error > 1e-3
    assert _evidence(erratum) == pytest.approx(erratum.error, rel=1e-12)


def test_derivation_records_recomputed() -> None:
    """The derivation-only slips, evaluated by the formulas their records state."""
    p, (q1, q2, q3) = GENERIC_PARAMETERS, EVIDENCE_Q
    by_id = {e.id: e for e in ERRATA}
    T = np.eye(4)
    for row in ((q1, 0, p.l1, 0), (q2, 0, p.l2, 0), (0, p.d3_offset + q3, 0, 0)):
        T = T @ cf.dh_transform(*row, modified=True)
    true = cf.end_effector_position(EVIDENCE_Q, p)
    assert by_id["2.1-convention"].error == pytest.approx(np.abs(T[:3, 3] - true).max(), rel=1e-12)
    np.testing.assert_allclose(
        T[:3, 3], [p.l1 + p.l2 * np.cos(q1), p.l2 * np.sin(q1), p.d3_offset + q3], atol=1e-15
    )
    assert by_id["A.13-sign"].error == pytest.approx(4 * p.l1 * p.l2 * abs(np.cos(q2)), rel=1e-12)
    assert by_id["2.46-sign"].error == pytest.approx(2 * p.m3 * p.g0, rel=1e-12)
    assert by_id["2.38-pseudo-inertia"].error == pytest.approx(p.m1 * p.l1, rel=1e-12)
    c1, s1 = np.cos(q1), np.sin(q1)
    inv = np.linalg.inv(cf.link_transforms(EVIDENCE_Q, p)[0])
    printed_inv = [-c1 * p.l1 * (c1 + s1), -c1 * p.l1 * (c1 - s1)]
    assert by_id["A.9-inverse"].error == pytest.approx(
        np.abs(np.subtract(printed_inv, inv[:2, 3])).max(), rel=1e-12
    )


@pytest.mark.parametrize(
    "params",
    [
        ScaraParameters(),
        GENERIC_PARAMETERS,
        ScaraParameters(m2=1.5, m3=1.5),
        ScaraParameters(l1=0.6, l2=0.4),
    ],
    ids=["thesis", "generic", "m2=m3", "l1!=l2"],
)
def test_printed_forms_deviate_exactly_where_errata_says(params: ScaraParameters) -> None:
    report = cross_check(params, samples=300, seed=5)
    assert report.unexplained == []
    assert report.passed, report.table()


def test_invisible_slips_are_invisible_with_the_thesis_lengths() -> None:
    report = cross_check(ScaraParameters(), samples=300, seed=6)
    assert (1, 0) not in report.printed_deviations["mass_matrix"]  # A.44-D21 needs l1 != l2
    report = cross_check(ScaraParameters(m2=1.0, m3=1.0), samples=300, seed=6)
    assert (0, 0) not in report.printed_deviations["mass_matrix"]  # A.44-D11 needs m2 != m3


def test_docs_are_generated_from_the_records() -> None:
    doc = (REPO / "docs" / "errata.md").read_text(encoding="utf-8")
    assert doc == errata_markdown(), "docs/errata.md is stale: run python scripts/update_docs.py"
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    assert errata_summary_markdown() in readme, (
        "README errata summary is stale: run python scripts/update_docs.py"
    )
    for e in ERRATA:
        assert f"`{e.id}`" in doc
