"""The symbolic audit of the thesis equations: records, coverage, compare on D(q), CLI."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest
import sympy as sp

from scara_pin import ERRATA
from scara_pin.cli.main import main
from scara_pin.core.exceptions import ParameterError
from scara_pin.thesis import symbolic as sy
from scara_pin.thesis.audit import AuditReport, audit, erratum_size, record_evidence, thesis_derivation
from scara_pin.thesis.thesis_equations import (
    COVERAGE,
    EQUATIONS,
    NOTATION_ERRATA,
    SOURCE_TAGS,
    PrintedEquation,
)

REPO = Path(__file__).resolve().parents[1]
BY_ID = {e.id: e for e in ERRATA}
NUMBERS = [f"2.{k}" for k in range(1, 52)] + [f"A.{k}" for k in range(1, 47)]

pytestmark = pytest.mark.slow  # the full audit takes ~30 s on the reference machine (once per session)


@pytest.fixture(scope="module")
def report() -> AuditReport:
    return audit()


def test_every_printed_object_differs_exactly_where_the_records_say(report: AuditReport) -> None:
    bad = [
        (i.equation.number, i.equation.label, i.comparison.differing) for i in report.items if not i.passed
    ]
    assert bad == []


def test_every_record_with_symbolic_evidence_holds(report: AuditReport) -> None:
    evidence = record_evidence(report)
    assert evidence and all(evidence.values()), evidence
    for e in ERRATA:
        assert ("symbolic" in e.evidence) == (e.id in evidence), e.id
        if e.kind == "symbolic":
            assert e.symbolic, e.id
    named = {i for eq in EQUATIONS for i in eq.errata.values()} | set(NOTATION_ERRATA.values())
    assert named <= set(BY_ID), named - set(BY_ID)


@pytest.mark.parametrize("erratum", [e for e in ERRATA if "symbolic" in e.evidence], ids=lambda e: e.id)
def test_printed_differs_and_corrected_equals_the_derivation(report: AuditReport, erratum: object) -> None:
    items = report.for_erratum(erratum.id)  # type: ignore[attr-defined]
    assert items
    for item in items:
        mine = {k for k, v in item.equation.errata.items() if v == erratum.id}  # type: ignore[attr-defined]
        differing = set(item.comparison.differing)
        assert differing and ("*" in mine or mine <= differing)
        for e in item.comparison.entries:
            if e.index in differing:
                assert e.difference != 0 if not isinstance(e.difference, sp.MatrixBase) else any(e.difference)
        assert item.corrected is None or item.corrected.equal


@pytest.mark.parametrize("erratum", [e for e in ERRATA if e.kind == "symbolic"], ids=lambda e: e.id)
def test_symbolic_record_size_is_reproduced(report: AuditReport, erratum: object) -> None:
    assert erratum.error == pytest.approx(erratum_size(erratum.id, report), rel=1e-12)  # type: ignore[attr-defined]


def test_sizes_of_earlier_records_are_reproduced_symbolically(report: AuditReport) -> None:
    for rid in ("2.1-convention", "2.46-sign", "2.38-pseudo-inertia", "A.13-sign", "A.42-D11", "A.44-D21"):
        assert erratum_size(rid, report) == pytest.approx(BY_ID[rid].error, rel=1e-12), rid


def test_compare_on_the_printed_mass_matrices_finds_exactly_the_known_entries(report: AuditReport) -> None:
    a42 = next(i for i in report.items if i.equation.number == "A.42")
    assert a42.comparison.differing == ((1, 1), (1, 2))
    assert a42.comparison[1, 1].hidden_when == ("m2 = m3",)
    assert a42.comparison[1, 2].hidden_when == ()
    a44 = next(i for i in report.items if i.equation.number == "A.44")
    assert a44.comparison.differing == ((1, 1), (2, 1))
    assert a44.comparison[1, 1].hidden_when == ("m2 = m3",)
    assert a44.comparison[2, 1].hidden_when == ("l1 = l2",)
    for rid, item, entry in (("A.42-D11", a42, (1, 1)), ("A.44-D11", a44, (1, 1)), ("A.44-D21", a44, (2, 1))):
        assert tuple(f"{a} = {b}" for a, b in BY_ID[rid].hidden_when) == item.comparison[entry].hidden_when


def test_printed_christoffel_symbols_are_the_derived_ones_relabelled(report: AuditReport) -> None:
    """A.34-index: the appendix's c_kij is (2.48)'s c_ijk, for all 27 symbols."""
    printed = {}
    for item in report.items:
        m = re.fullmatch(r"c_(\d)jk.*", item.equation.label)
        if m:
            for e in item.comparison.entries:
                key = (int(m.group(1)), e.index[0], e.index[1])
                printed[key] = e.printed
    assert len(printed) == 27
    c = thesis_derivation().christoffel
    assert all(sy.is_zero(printed[k, i, j] - c[i, j, k]) for i, j, k in c)


def test_coverage_lists_every_equation_number_once() -> None:
    assert [c.number for c in COVERAGE] == NUMBERS
    assert {c.status for c in COVERAGE} == {"checked, correct", "erratum", "not checkable"}
    listed = set(NUMBERS) | {f"2.{k}" for k in range(32, 36)}
    assert {n for n, _ in SOURCE_TAGS} <= listed
    for n, where in SOURCE_TAGS:
        if where == "appendix A" and n.startswith("2."):
            assert any(f"tagged ({n})" in c.where for c in COVERAGE), n
    doc = (REPO / "docs" / "errata.md").read_text(encoding="utf-8")
    for n in NUMBERS:
        assert f"| ({n}) |" in doc, n


def test_coverage_matches_the_thesis_text() -> None:
    """Re-extract the tags from the thesis text: ``SCARA_PIN_THESIS``, or the project's
    ``shared/thesis/thesis.md`` beside the checkout (where CI has it; required there)."""
    default = Path(__file__).resolve().parents[2] / "shared" / "thesis" / "thesis.md"
    path = Path(os.environ.get("SCARA_PIN_THESIS") or default)
    if not path.is_file():
        if os.environ.get("CI") == "true":
            pytest.fail(f"the thesis text is missing at {path}: CI checks the coverage table against it")
        pytest.skip(f"the thesis Markdown is not at {path} (set SCARA_PIN_THESIS)")
    text = path.read_text(encoding="utf-8")
    ch2 = text[text.index("## Chapter II") : text.index("## Chapter III")]
    app = text[text.index("## APPENDIX A") : text.index("## APPENDIX B")]
    found = {(t, "chapter 2") for t in re.findall(r"\\tag\{([^}]*)\}", ch2)}
    found |= {(t, "appendix A") for t in re.findall(r"\\tag\{([^}]*)\}", app)}
    found |= {(t, "appendix A") for t in re.findall(r"\$ \((A\.\d+)\)", app)}
    assert found == set(SOURCE_TAGS)


def test_cli_audit_exit_codes_and_formats(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["audit"]) == 0
    out = capsys.readouterr().out
    assert "records evidenced" in out and "BAD" not in out
    assert main(["audit", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["passed"] and all(data["records"].values())
    assert main(["audit", "--markdown"]) == 0
    md = capsys.readouterr().out
    assert "| (A.42) | D(q) | erratum `A.42-D11`, `A.42-D12` |" in md and "m2 = m3" in md


def test_a_wrong_record_fails_the_audit_and_the_cli(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from scara_pin.thesis import audit as audit_module
    from scara_pin.thesis.thesis_equations import PrintedEquation

    a42 = next(eq for eq in EQUATIONS if eq.number == "A.42")
    wrong = (
        PrintedEquation(
            "A.42",
            "D(q) with D12 left out of the record",
            "matrix",
            "D",
            a42.printed,
            errata={(1, 1): "A.42-D11"},
        ),
        PrintedEquation(
            "A.18",
            "U_11 claimed wrong",
            "matrix",
            "U[1,1]",
            next(eq for eq in EQUATIONS if eq.number == "A.18").printed,
            errata={(1, 1): "A.1-Py"},
        ),
    )
    bad = audit(wrong)
    assert not bad.passed and [i.passed for i in bad.items] == [False, False]
    assert bad.items[0].comparison.differing == ((1, 1), (1, 2))
    monkeypatch.setattr(audit_module, "audit", lambda: bad)
    assert main(["audit"]) == 1
    assert "disagree with the record" in capsys.readouterr().out


def test_a_users_printed_equation_is_parsed_never_evaluated(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    payload = f"__import__('os').system('touch {marker}')"
    for eq in (
        PrintedEquation("X", "x", "matrix", "D", payload),
        PrintedEquation("X", "x", "matrix", "MJ", "1,0,0;0,1,0;0,0,1", corrected={(1, 1): payload}),
    ):
        with pytest.raises(ParameterError, match="is not allowed"):
            audit((eq,))
    assert not marker.exists()
    with pytest.raises(ParameterError, match="uses more than comparisons"):
        audit((PrintedEquation("X", "x", "cases", "U", "__import__('os'): 0"),))
    with pytest.raises(ParameterError, match="kind must be"):
        audit((PrintedEquation("X", "x", "table", "D", "1"),))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="derived must be one of"):
        audit((PrintedEquation("X", "x", "matrix", "D", "1", context="link"),))
    with pytest.raises(ParameterError, match="tuple of PrintedEquation"):
        audit("D")  # type: ignore[arg-type]
    item = audit((PrintedEquation("A.46", "g", "matrix", "g", "0; 0; m3*g0"),)).items[0]
    assert item.passed and item.comparison.equal
