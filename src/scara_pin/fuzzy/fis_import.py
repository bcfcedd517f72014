"""Read MATLAB ``.fis`` and fuzzylite ``.fll`` files into a :class:`~scara_pin.fuzzy.tsk.TSKFis`.

The inverse of :mod:`scara_pin.fuzzy.tsk`, for the systems the TSK engine evaluates: two
inputs, one output, Sugeno / Takagi-Sugeno, AND rules.

Supported
    Input terms ``trimf``/``Triangle``, ``trapmf``/``Trapezoid`` (``±Inf`` shoulders),
    ``gaussmf``/``Gaussian``, ``gauss2mf``/``GaussianProduct``, ``gbellmf``/``Bell`` (fuzzylite
    terms may carry a trailing height of 1); output terms ``constant``/``Constant`` and
    ``linear``/``Linear`` (one coefficient per input, then the constant); rule weights
    (``(w)`` / ``with w``, in [0, 1]); AND ``min``/``prod`` (``Minimum``/``AlgebraicProduct``);
    defuzzification ``wtaver``/``wtsum`` (``WeightedAverage``/``WeightedSum``). Rules absent
    from the file get weight 0 (the weighted firing must stay positive for ``wtaver``).

Not supported, raising :class:`~scara_pin.core.exceptions.FISUnsupportedError` that names the
feature and the line: Mamdani systems or output terms, OR rules, hedges and negation
(``not``, ``very``, MATLAB negative indices), rules that ignore an input (index 0), other
defuzzifiers, other AND operators, rule activation methods other than ``General``, disabled
variables or rule blocks, more or fewer than two inputs or one output, two rules with the
same antecedent, a locked output range (fuzzylite ``lock-range: true`` on the output).

Malformed files (truncated, unknown membership function, wrong number of parameters, a rule
naming a missing input or term, non-numbers, NaN) raise
:class:`~scara_pin.core.exceptions.FISFormatError` with the line number. Files are limited to
:data:`MAX_FILE_BYTES` and each variable to :data:`MAX_TERMS` terms, checked before anything
is allocated from them.

The engine always clips the inputs to their ranges (fuzzylite ``lock-range: true``); MATLAB
and an input with ``lock-range: false`` agree with it inside the ranges.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path

import numpy as np

from ..core.exceptions import FISFormatError, FISUnsupportedError, ScaraPinError
from .fuzzy_sets import (
    Bell,
    FuzzyInput,
    Gaussian,
    Gaussian2,
    MembershipFunction,
    Trapezoid,
    Triangle,
    TSKOutput,
)
from .tsk import TSKFis

__all__ = ["MAX_FILE_BYTES", "MAX_TERMS", "load_fis", "parse_fis", "parse_fll"]

MAX_FILE_BYTES = 1_000_000
"""Largest accepted file (a 64 × 64-rule system in either format is ≈ 0.3 MB)."""

MAX_TERMS = 64
"""Largest number of terms per variable (MAX_TERMS² rules)."""

_NUMBER = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[Ii]nf)")

# name → (MATLAB params → ours, parameter count)
_MATLAB_MFS: dict[str, tuple[Callable[..., MembershipFunction], int]] = {
    "trimf": (lambda a, b, c: Triangle(a, b, c), 3),
    "trapmf": (lambda a, b, c, d: Trapezoid(a, b, c, d), 4),
    "gaussmf": (lambda sigma, c: Gaussian(c, sigma), 2),
    "gauss2mf": (lambda s1, c1, s2, c2: Gaussian2(c1, s1, c2, s2), 4),
    "gbellmf": (lambda a, b, c: Bell(c, a, b), 3),
}
_FLL_TERMS: dict[str, tuple[Callable[..., MembershipFunction], int]] = {
    "Triangle": (lambda a, b, c: Triangle(a, b, c), 3),
    "Trapezoid": (lambda a, b, c, d: Trapezoid(a, b, c, d), 4),
    "Gaussian": (lambda m, s: Gaussian(m, s), 2),
    "GaussianProduct": (lambda ma, sa, mb, sb: Gaussian2(ma, sa, mb, sb), 4),
    "Bell": (lambda c, w, s: Bell(c, w, s), 3),
}
_OTHER_MATLAB_MFS = ("sigmf", "dsigmf", "psigmf", "pimf", "smf", "zmf", "linsmf", "linzmf")
_OTHER_FLL_TERMS = (
    "Binary",
    "Concave",
    "Cosine",
    "Discrete",
    "Function",
    "PiShape",
    "Ramp",
    "Rectangle",
    "SShape",
    "SemiEllipse",
    "Sigmoid",
    "SigmoidDifference",
    "SigmoidProduct",
    "Spike",
    "ZShape",
)
_HEDGES = ("not", "very", "somewhat", "seldom", "extremely", "any")


@dataclass
class _Variable:
    name: str
    line: int
    universe: tuple[float, float] | None = None
    terms: list[tuple[str, MembershipFunction, int]] = field(default_factory=list)


@dataclass
class _Output:
    name: str
    line: int
    terms: list[tuple[str, tuple[float, float, float], bool, int]] = field(default_factory=list)


@dataclass
class _System:
    """What a parser collected, before it becomes a :class:`TSKFis`."""

    source: str
    name: str = "tsk"
    and_method: str = "min"
    defuzzifier: str = "wtaver"
    inputs: list[_Variable] = field(default_factory=list)
    output: _Output | None = None
    rules: list[tuple[int, int, int, float, int]] = field(default_factory=list)  # i, j, k, w, line

    def fail(self, line: int, message: str) -> FISFormatError:
        return FISFormatError(f"{self.source}, line {line}: {message}")

    def unsupported(self, line: int, message: str) -> FISUnsupportedError:
        return FISUnsupportedError(
            f"{self.source}, line {line}: {message} is not supported by the TSK engine"
        )

    def build(self, last_line: int) -> TSKFis:
        if len(self.inputs) != 2:
            raise self.fail(
                last_line, f"expected 2 input variables, found {len(self.inputs)} (truncated file?)"
            )
        if self.output is None:
            raise self.fail(last_line, "no output variable (truncated file?)")
        inputs = []
        for v in self.inputs:
            if v.universe is None:
                raise self.fail(v.line, f"input {v.name!r} has no range")
            if not v.terms:
                raise self.fail(v.line, f"input {v.name!r} has no terms")
            try:
                inputs.append(
                    FuzzyInput(v.name, v.universe, tuple(t[1] for t in v.terms), tuple(t[0] for t in v.terms))
                )
            except ScaraPinError as exc:
                raise self.fail(v.line, str(exc)) from exc
        out = self.output
        if not out.terms:
            raise self.fail(out.line, f"output {out.name!r} has no terms")
        coef = np.array([t[1] for t in out.terms])
        linear = any(t[2] for t in out.terms)
        try:
            output = TSKOutput(
                out.name, tuple(t[0] for t in out.terms), coef[:, 2], coef[:, :2] if linear else None
            )
        except ScaraPinError as exc:
            raise self.fail(out.line, f"output {out.name!r}: {exc}") from exc
        if not self.rules:
            raise self.fail(last_line, "no rules (truncated file?)")
        shape = (len(inputs[0].terms), len(inputs[1].terms))
        table = np.zeros(shape, dtype=np.intp)
        weights = np.zeros(shape)
        seen: dict[tuple[int, int], int] = {}
        for i, j, k, w, line in self.rules:
            if (i, j) in seen:
                raise self.unsupported(
                    line, f"a second rule with the antecedent of line {seen[i, j]} (one rule per term pair)"
                )
            seen[i, j] = line
            table[i, j], weights[i, j] = k, w
        try:
            return TSKFis(
                (inputs[0], inputs[1]),
                output,
                table,
                "min" if self.and_method == "min" else "product",
                self.name,
                rule_weights=weights,
                defuzzifier="wtaver" if self.defuzzifier == "wtaver" else "wtsum",
            )
        except ScaraPinError as exc:
            raise self.fail(self.rules[0][4], str(exc)) from exc


def _numbers(system: _System, line: int, text: str, what: str) -> list[float]:
    words = text.split()
    if not all(_NUMBER.fullmatch(w) for w in words):
        raise system.fail(line, f"{what}: expected numbers, got {text.strip()!r}")
    return [float(w) for w in words]


def _weight(system: _System, line: int, text: str) -> float:
    values = _numbers(system, line, text, "rule weight")
    w = values[0] if len(values) == 1 else float("nan")  # none, or several: not one weight
    if not 0.0 <= w <= 1.0:
        raise system.fail(line, f"rule weight {text.strip()!r} must be a number in [0, 1]")
    return w


def _term(
    system: _System,
    line: int,
    kinds: dict[str, tuple[Callable[..., MembershipFunction], int]],
    others: tuple[str, ...],
    kind: str,
    params: list[float],
    height_allowed: bool,
) -> MembershipFunction:
    if kind not in kinds:
        if kind in others:
            raise system.unsupported(line, f"membership function {kind!r}")
        raise system.fail(line, f"unknown membership function {kind!r}; known: {', '.join(kinds)}")
    make, n = kinds[kind]
    if height_allowed and len(params) == n + 1:
        if params[-1] != 1.0:
            raise system.unsupported(line, f"a term height of {params[-1]!r} (only 1)")
        params = params[:-1]
    if len(params) != n:
        raise system.fail(line, f"{kind} takes {n} parameters, got {len(params)}: {params}")
    try:
        return make(*params)
    except ScaraPinError as exc:
        raise system.fail(line, f"{kind} {params}: {exc}") from exc


def _check_terms(system: _System, line: int, count: int, what: str) -> None:
    if count > MAX_TERMS:
        raise system.fail(line, f"{what} has more than {MAX_TERMS} terms")


# --------------------------------------------------------------------------------- MATLAB .fis

_FIS_SECTION = re.compile(r"\[(System|Input\d+|Output\d+|Rules)\]")
_FIS_KEY = re.compile(r"(\w+)\s*=\s*(.*)")
_FIS_MF = re.compile(r"'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\]]*)\]")
_FIS_RULE = re.compile(r"([-\d\s]+),([-\d\s]+)\(([^)]*)\)\s*:\s*(\d+)")


def _quoted(system: _System, line: int, value: str) -> str:
    if len(value) < 2 or value[0] != "'" or value[-1] != "'":
        raise system.fail(line, f"expected a quoted string, got {value!r}")
    return value[1:-1]


def _int(system: _System, line: int, value: str) -> int:
    if not value.isdigit():
        raise system.fail(line, f"expected a non-negative integer, got {value!r}")
    return int(value)


def parse_fis(text: str, source: str = "<fis>") -> TSKFis:
    """Parse MATLAB Fuzzy Logic Toolbox ``.fis`` text (Sugeno) into a :class:`TSKFis`.

    Raises
    ------
    FISUnsupportedError
        For features the engine lacks (module docstring), naming the feature and the line.
    FISFormatError
        For malformed text, with the line number.
    """
    if not isinstance(text, str):
        raise FISFormatError(f"{source}: the text must be a str, got {type(text).__name__}")
    system = _System(source)
    if len(text) > MAX_FILE_BYTES:
        raise system.fail(1, f"text longer than {MAX_FILE_BYTES} characters")
    section = ""
    declared: dict[str, int] = {}  # NumInputs, NumRules, NumMFs per section (by its line)
    seen_sections: list[str] = []
    lines = text.splitlines()
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith(("%", "#")):
            continue
        header = _FIS_SECTION.fullmatch(line)
        if header:
            section = header.group(1)
            if section in seen_sections:
                raise system.fail(number, f"section [{section}] appears twice")
            seen_sections.append(section)
            if section.startswith("Input"):
                if int(section[5:]) != len(system.inputs) + 1:
                    raise system.fail(number, f"[{section}] out of order")
                if len(system.inputs) == 2:
                    raise system.unsupported(number, "a third input")
                system.inputs.append(_Variable(f"input{section[5:]}", number))
            elif section.startswith("Output"):
                if section != "Output1":
                    raise system.unsupported(number, "a second output")
                system.output = _Output("output1", number)
            continue
        if line.startswith("["):
            raise system.fail(number, f"unknown section {line!r}")
        if not section:
            raise system.fail(number, f"{line!r} before the [System] section")
        if section == "Rules":
            _fis_rule(system, number, line)
            continue
        match = _FIS_KEY.fullmatch(line)
        if not match:
            raise system.fail(number, f"expected Key=value, got {line!r}")
        key, value = match.group(1), match.group(2).strip()
        if section == "System":
            _fis_system_key(system, number, key, value, declared)
        elif section.startswith("Input"):
            _fis_input_key(system, number, key, value, system.inputs[-1], declared)
        else:
            _fis_output_key(system, number, key, value, declared)
    last = len(lines)
    for what, expected, got in (
        ("inputs", declared.get("NumInputs"), len(system.inputs)),
        ("rules", declared.get("NumRules"), len(system.rules)),
    ):
        if expected is not None and expected != got:
            raise system.fail(last, f"the file declares {expected} {what} but has {got} (truncated?)")
    for v in system.inputs:
        if declared.get(f"mfs:{v.line}") != len(v.terms):
            raise system.fail(
                v.line, f"{v.name!r} declares {declared.get(f'mfs:{v.line}')} MFs but has {len(v.terms)}"
            )
    if system.output is not None and declared.get(f"mfs:{system.output.line}") != len(system.output.terms):
        raise system.fail(system.output.line, f"{system.output.name!r}: NumMFs does not match its MFs")
    if "Type" not in declared:
        raise system.fail(last, "no [System] Type (truncated file?)")
    return system.build(last)


def _fis_system_key(system: _System, line: int, key: str, value: str, declared: dict[str, int]) -> None:
    if key == "Name":
        system.name = _quoted(system, line, value)
    elif key == "Type":
        kind = _quoted(system, line, value).lower()
        if kind != "sugeno":
            raise system.unsupported(line, f"Type={value} (a {kind.capitalize()} system; only Sugeno)")
        declared["Type"] = 1
    elif key in ("NumInputs", "NumOutputs", "NumRules"):
        n = _int(system, line, value)
        if key == "NumInputs" and n != 2:
            raise system.unsupported(line, f"NumInputs={n} (the engine has exactly 2 inputs)")
        if key == "NumOutputs" and n != 1:
            raise system.unsupported(line, f"NumOutputs={n} (the engine has exactly 1 output)")
        if key == "NumRules" and n > MAX_TERMS**2:
            raise system.fail(line, f"NumRules={n} exceeds {MAX_TERMS**2}")
        declared[key] = n
    elif key == "AndMethod":
        method = _quoted(system, line, value)
        if method not in ("min", "prod"):
            raise system.unsupported(line, f"AndMethod={value} (only 'min' or 'prod')")
        system.and_method = method
    elif key == "DefuzzMethod":
        method = _quoted(system, line, value)
        if method not in ("wtaver", "wtsum"):
            raise system.unsupported(line, f"DefuzzMethod={value} (only 'wtaver' or 'wtsum')")
        system.defuzzifier = method
    elif key not in ("Version", "OrMethod", "ImpMethod", "AggMethod"):
        raise system.fail(line, f"unknown [System] key {key!r}")


def _fis_input_key(
    system: _System, line: int, key: str, value: str, v: _Variable, declared: dict[str, int]
) -> None:
    if key == "Name":
        v.name = _quoted(system, line, value)
    elif key == "Range":
        nums = _numbers(system, line, value.strip("[]"), "Range")
        if len(nums) != 2 or not (value.startswith("[") and value.endswith("]")):
            raise system.fail(line, f"Range must be [lo hi], got {value!r}")
        v.universe = (nums[0], nums[1])
    elif key == "NumMFs":
        declared[f"mfs:{v.line}"] = _int(system, line, value)
        _check_terms(system, line, declared[f"mfs:{v.line}"], v.name)
    elif key.startswith("MF") and key[2:].isdigit():
        name, kind, params = _fis_mf(system, line, key, value, len(v.terms))
        v.terms.append((name, _term(system, line, _MATLAB_MFS, _OTHER_MATLAB_MFS, kind, params, False), line))
        _check_terms(system, line, len(v.terms), v.name)
    else:
        raise system.fail(line, f"unknown input key {key!r}")


def _fis_mf(system: _System, line: int, key: str, value: str, count: int) -> tuple[str, str, list[float]]:
    if int(key[2:]) != count + 1:
        raise system.fail(line, f"{key} out of order (expected MF{count + 1})")
    match = _FIS_MF.fullmatch(value)
    if not match:
        raise system.fail(line, f"expected MFk='name':'type',[params], got {key}={value}")
    return match.group(1), match.group(2), _numbers(system, line, match.group(3), match.group(2))


def _fis_output_key(system: _System, line: int, key: str, value: str, declared: dict[str, int]) -> None:
    out = system.output
    assert out is not None  # set when the section opened
    if key == "Name":
        out.name = _quoted(system, line, value)
    elif key == "Range":
        _numbers(system, line, value.strip("[]"), "Range")  # MATLAB keeps it for plots only
    elif key == "NumMFs":
        declared[f"mfs:{out.line}"] = _int(system, line, value)
        _check_terms(system, line, declared[f"mfs:{out.line}"], out.name)
    elif key.startswith("MF") and key[2:].isdigit():
        name, kind, params = _fis_mf(system, line, key, value, len(out.terms))
        if kind == "constant" and len(params) == 1:
            out.terms.append((name, (0.0, 0.0, params[0]), False, line))
        elif kind == "linear" and len(params) == 3:
            out.terms.append((name, (params[0], params[1], params[2]), True, line))
        elif kind in ("constant", "linear"):
            need = 1 if kind == "constant" else 3
            raise system.fail(line, f"{kind} output takes {need} parameter(s), got {len(params)}: {params}")
        elif kind in _MATLAB_MFS or kind in _OTHER_MATLAB_MFS:
            raise system.unsupported(
                line, f"a Mamdani output term ({kind!r}; Sugeno outputs are constant or linear)"
            )
        else:
            raise system.fail(line, f"unknown output type {kind!r}; use 'constant' or 'linear'")
        _check_terms(system, line, len(out.terms), out.name)
    else:
        raise system.fail(line, f"unknown output key {key!r}")


def _fis_rule(system: _System, line: int, text: str) -> None:
    match = _FIS_RULE.fullmatch(text)
    if not match:
        raise system.fail(line, f"expected a rule 'i j, k (weight) : connection', got {text!r}")
    antecedent, consequent = (
        [int(w) for w in group.split()] if re.fullmatch(r"[-\d\s]+", group) else []
        for group in (match.group(1), match.group(2))
    )
    if match.group(4) == "2":
        raise system.unsupported(line, "an OR rule (connection 2)")
    if match.group(4) != "1":
        raise system.fail(line, f"rule connection must be 1 (AND) or 2 (OR), got {match.group(4)}")
    if len(antecedent) != len(system.inputs) or len(consequent) != 1:
        raise system.fail(
            line, f"a rule needs {len(system.inputs)} input indices and 1 output index, got {text!r}"
        )
    if any(i < 0 for i in (*antecedent, *consequent)):
        raise system.unsupported(line, "a negated term (NOT, a negative index)")
    if 0 in antecedent:
        raise system.unsupported(line, "a rule that ignores an input (index 0)")
    out = system.output
    for index, v in zip(antecedent, system.inputs, strict=True):
        if index > len(v.terms):
            raise system.fail(
                line, f"rule refers to MF {index} of input {v.name!r}, which has {len(v.terms)}"
            )
    n_out = 0 if out is None else len(out.terms)
    if not 1 <= consequent[0] <= n_out:
        raise system.fail(line, f"rule refers to output MF {consequent[0]}, the output has {n_out}")
    weight = _weight(system, line, match.group(3))
    system.rules.append((antecedent[0] - 1, antecedent[1] - 1, consequent[0] - 1, weight, line))


# ----------------------------------------------------------------------------- fuzzylite .fll


def parse_fll(text: str, source: str = "<fll>") -> TSKFis:
    """Parse FuzzyLite Language text (Takagi-Sugeno) into a :class:`TSKFis`.

    Raises
    ------
    FISUnsupportedError
        For features the engine lacks (module docstring), naming the feature and the line.
    FISFormatError
        For malformed text, with the line number.
    """
    if not isinstance(text, str):
        raise FISFormatError(f"{source}: the text must be a str, got {type(text).__name__}")
    system = _System(source)
    if len(text) > MAX_FILE_BYTES:
        raise system.fail(1, f"text longer than {MAX_FILE_BYTES} characters")
    block, rule_blocks = "", 0
    raw_rules: list[tuple[str, int]] = []
    lines = text.splitlines()
    for number, raw in enumerate(lines, start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        key, sep, value = line.partition(":")
        if not sep:
            raise system.fail(number, f"expected 'key: value', got {line!r}")
        value = value.strip()
        if key == "Engine":
            system.name = value or "tsk"
        elif key == "InputVariable":
            if len(system.inputs) == 2:
                raise system.unsupported(number, "a third input variable")
            block = "input"
            system.inputs.append(_Variable(value, number))
        elif key == "OutputVariable":
            if system.output is not None:
                raise system.unsupported(number, "a second output variable")
            block = "output"
            system.output = _Output(value, number)
        elif key == "RuleBlock":
            rule_blocks += 1
            if rule_blocks > 1:
                raise system.unsupported(number, "a second rule block")
            block = "rules"
        elif key == "description":
            continue
        elif not block:
            raise system.fail(number, f"{key!r} outside a variable or rule block")
        elif block == "rules":
            _fll_rule_block_key(system, number, key, value, raw_rules)
        else:
            _fll_variable_key(system, number, key, value, block)
    last = len(lines)
    if len(raw_rules) > MAX_TERMS**2:
        raise system.fail(raw_rules[MAX_TERMS**2][1], f"more than {MAX_TERMS**2} rules")
    for text_rule, number in raw_rules:
        _fll_rule(system, number, text_rule)
    if rule_blocks == 0:
        raise system.fail(last, "no RuleBlock (truncated file?)")
    return system.build(last)


def _fll_variable_key(system: _System, line: int, key: str, value: str, block: str) -> None:
    if key == "enabled":
        if value != "true":
            raise system.unsupported(line, f"a disabled variable (enabled: {value})")
    elif key == "range":
        nums = _numbers(system, line, value, "range")
        if len(nums) != 2:
            raise system.fail(line, f"range takes 2 numbers, got {value!r}")
        if block == "input":
            system.inputs[-1].universe = (nums[0], nums[1])
    elif key == "lock-range":
        if value not in ("true", "false"):
            raise system.fail(line, f"lock-range must be true or false, got {value!r}")
        if block == "output" and value == "true":
            raise system.unsupported(line, "a locked output range (lock-range: true on the output)")
    elif key == "term":
        words = value.split()
        if len(words) < 2:
            raise system.fail(line, f"expected 'term: NAME Kind parameters', got {value!r}")
        name, kind, rest = words[0], words[1], " ".join(words[2:])
        if block == "input":
            v = system.inputs[-1]
            params = _numbers(system, line, rest, kind)
            v.terms.append(
                (name, _term(system, line, _FLL_TERMS, _OTHER_FLL_TERMS, kind, params, True), line)
            )
            _check_terms(system, line, len(v.terms), v.name)
        else:
            _fll_output_term(system, line, name, kind, rest)
    elif block == "output" and key in ("aggregation", "defuzzifier", "default", "lock-previous"):
        _fll_output_key(system, line, key, value)
    else:
        raise system.fail(line, f"unknown {block} variable key {key!r}")


def _fll_output_key(system: _System, line: int, key: str, value: str) -> None:
    if key == "aggregation" and value not in ("none", ""):
        raise system.unsupported(line, f"aggregation {value!r} (TSK rules add up without one: use none)")
    if key == "defuzzifier":
        words = value.split()
        kind = words[0] if words else ""
        if kind not in ("WeightedAverage", "WeightedSum"):
            raise system.unsupported(line, f"defuzzifier {value!r} (only WeightedAverage or WeightedSum)")
        if len(words) > 1 and words[1] not in ("TakagiSugeno", "Automatic"):
            raise system.unsupported(line, f"defuzzifier type {words[1]!r} (only TakagiSugeno)")
        system.defuzzifier = "wtaver" if kind == "WeightedAverage" else "wtsum"
    if key == "lock-previous" and value not in ("false", ""):
        raise system.unsupported(line, f"lock-previous: {value}")


def _fll_output_term(system: _System, line: int, name: str, kind: str, rest: str) -> None:
    out = system.output
    assert out is not None
    if kind == "Constant":
        nums = _numbers(system, line, rest, kind)
        if len(nums) != 1:
            raise system.fail(line, f"Constant takes 1 parameter, got {len(nums)}: {nums}")
        out.terms.append((name, (0.0, 0.0, nums[0]), False, line))
    elif kind == "Linear":
        nums = _numbers(system, line, rest, kind)
        if len(nums) != 3:
            raise system.fail(line, f"Linear takes 3 coefficients (2 inputs + constant), got {len(nums)}")
        out.terms.append((name, (nums[0], nums[1], nums[2]), True, line))
    elif kind in _FLL_TERMS or kind in _OTHER_FLL_TERMS:
        raise system.unsupported(line, f"a Mamdani output term ({kind}; TSK outputs are Constant or Linear)")
    else:
        raise system.fail(line, f"unknown output term kind {kind!r}; use Constant or Linear")
    _check_terms(system, line, len(out.terms), out.name)


def _fll_rule_block_key(
    system: _System, line: int, key: str, value: str, rules: list[tuple[str, int]]
) -> None:
    if key == "enabled":
        if value != "true":
            raise system.unsupported(line, f"a disabled rule block (enabled: {value})")
    elif key == "conjunction":
        if value not in ("Minimum", "AlgebraicProduct"):
            raise system.unsupported(line, f"conjunction {value!r} (only Minimum or AlgebraicProduct)")
        system.and_method = "min" if value == "Minimum" else "prod"
    elif key in ("disjunction", "implication"):
        return  # unused: no OR rules; TSK consequents are not implicated
    elif key == "activation":
        if value not in ("General", ""):
            raise system.unsupported(line, f"activation {value!r} (only General)")
    elif key == "rule":
        rules.append((value, line))
    else:
        raise system.fail(line, f"unknown rule block key {key!r}")


def _fll_rule(system: _System, line: int, text: str) -> None:
    words = text.split()
    if any(w in ("or", "OR") for w in words):
        raise system.unsupported(line, "an OR rule")
    hedges = [w for w in words if w in _HEDGES]
    if hedges:
        raise system.unsupported(line, f"the hedge {hedges[0]!r}")
    weight = 1.0
    if "with" in words:
        at = words.index("with")
        weight = _weight(system, line, " ".join(words[at + 1 :]))
        words = words[:at]
    if len(words) < 4 or words[0] != "if" or "then" not in words:
        raise system.fail(line, f"expected 'if A is X and B is Y then Z is W', got {text!r}")
    then = words.index("then")
    premise, conclusion = words[1:then], words[then + 1 :]
    if len(premise) == 3:
        raise system.unsupported(line, "a rule on one input only")
    if len(premise) != 7 or premise[1] != "is" or premise[3] != "and" or premise[5] != "is":
        raise system.fail(line, f"expected 'if A is X and B is Y', got {' '.join(words[:then])!r}")
    if len(conclusion) != 3 or conclusion[1] != "is":
        raise system.fail(line, f"expected 'then Z is W' with one output, got {' '.join(conclusion)!r}")
    names = [v.name for v in system.inputs]
    index: dict[int, int] = {}
    for variable, term in ((premise[0], premise[2]), (premise[4], premise[6])):
        if variable not in names:
            raise system.fail(line, f"rule refers to input {variable!r}; the inputs are {names}")
        v = system.inputs[names.index(variable)]
        terms = [t[0] for t in v.terms]
        if term not in terms:
            raise system.fail(line, f"rule refers to term {term!r} of input {variable!r}, which has {terms}")
        index[names.index(variable)] = terms.index(term)
    if len(index) != 2:
        raise system.fail(line, f"both antecedents name input {premise[0]!r}")
    out = system.output
    if out is None or conclusion[0] != out.name:
        raise system.fail(line, f"rule concludes on {conclusion[0]!r}, not on the output variable")
    out_terms = [t[0] for t in out.terms]
    if conclusion[2] not in out_terms:
        raise system.fail(
            line, f"rule refers to output term {conclusion[2]!r}, which is not among {out_terms}"
        )
    system.rules.append((index[0], index[1], out_terms.index(conclusion[2]), weight, line))


def load_fis(path: str | PathLike[str]) -> TSKFis:
    """Read a ``.fis`` (MATLAB) or ``.fll`` (fuzzylite) file into a :class:`TSKFis`.

    Raises
    ------
    FISFormatError
        Unreadable, too large (> :data:`MAX_FILE_BYTES`), not UTF-8, an unknown suffix, or
        malformed (with the line number).
    FISUnsupportedError
        A feature the engine lacks.
    """
    if not isinstance(path, str | PathLike) or "\x00" in str(path):
        raise FISFormatError(f"a fuzzy system file path must be a str or path-like, got {path!r}")
    p = Path(path)
    if p.exists() and not p.is_file():  # a pipe would block at open, a device never end
        raise FISFormatError(f"{p} is not a regular file; give a .fis or .fll file")
    if p.suffix.lower() not in (".fis", ".fll"):
        raise FISFormatError(f"{p}: unknown suffix {p.suffix!r}; expected .fis (MATLAB) or .fll (fuzzylite)")
    try:
        with p.open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise FISFormatError(f"cannot read {p}: {exc.strerror or exc}") from exc
    if len(data) > MAX_FILE_BYTES:
        raise FISFormatError(f"{p} is larger than {MAX_FILE_BYTES} bytes; not a fuzzy system file?")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FISFormatError(f"{p} is not UTF-8 text: {exc}") from exc
    return parse_fis(text, str(p)) if p.suffix.lower() == ".fis" else parse_fll(text, str(p))
