"""Every value the package uses that the thesis does not give, in one registry.

The thesis states one result — a tracking error "0.012 at most" (§4.3) — and, for the run
behind it, only the shape of the desired motion ("sinusoidal for the two revolute joints,
and linear function for the prismatic joint", §1.5), the kinematics (Table 4.1), g0 (eq.
A.46), the universe [-90, 90] of the FLC inputs (§3.3.6.2(a)), the rule table (Table 3.1),
one consequent (PS = 0.0431, §3.3.6.2(b)) and min-max inference (ch. 5). Everything else —
amplitudes, frequencies, the ramp rate, duration, initial state, sample rate, the gains
G1-G9, membership shapes, the other consequents, the plant's masses, drives, friction and
limits — is an *assumption* of this package. :data:`REGISTRY` lists each with its value,
unit, reason and the thesis passage that leaves it open.

Values are read from the code defaults they describe (the trajectory, gain and controller
constructors, :class:`~scara_pin.thesis.parameters.ScaraParameters`), so the registry cannot drift
from what runs. The plant entries reuse :data:`scara_pin.thesis.parameters.ASSUMPTIONS`.
"""

from __future__ import annotations

import inspect
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from ..control.controllers import PID, ComputedTorquePD, Controller, FuzzyGains, FuzzyPD
from ..fuzzy.tsk import THESIS_OUTPUT_CONSTANTS, THESIS_TERM_NAMES
from ..sim.metrics import STEADY_FROM
from ..sim.simulation import simulate
from ..sim.trajectory import ThesisTrajectory
from ..thesis.parameters import ASSUMPTIONS as PARAMETER_ASSUMPTIONS

__all__ = [
    "DEFAULT_DT",
    "DEFAULT_DURATION",
    "REGISTRY",
    "AssumedValue",
    "AssumptionRegistry",
]

DEFAULT_DURATION = 10.0
"""Simulated time of a tracking run in [s] (an assumption: the thesis plots give no time axis)."""
DEFAULT_DT = 1e-3
"""Integration step in [s], equal to the default control period (an assumption)."""


@dataclass(frozen=True)
class AssumedValue:
    """One value the thesis does not give.

    Attributes
    ----------
    key : str
        Stable identifier (``"scenario.amplitude"``), the key of :meth:`AssumptionRegistry.to_dict`.
    value : Any
        The value used, JSON-ready (numbers in SI units, or a short description).
    unit : str
        SI unit(s), per joint where they differ (``"rad, rad, m"``), ``"-"`` if none.
    why : str
        Why this value was chosen.
    thesis : str
        The thesis passage that leaves the value open.
    where : str
        The code that holds the value (change it there).
    """

    key: str
    value: Any
    unit: str
    why: str
    thesis: str
    where: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (without the key)."""
        return {
            "value": self.value,
            "unit": self.unit,
            "why": self.why,
            "thesis": self.thesis,
            "where": self.where,
        }


@dataclass(frozen=True)
class AssumptionRegistry:
    """An ordered, read-only collection of :class:`AssumedValue` (look-up by key)."""

    entries: tuple[AssumedValue, ...]

    def __iter__(self) -> Iterator[AssumedValue]:
        return iter(self.entries)

    def __len__(self) -> int:
        return len(self.entries)

    def __getitem__(self, key: str) -> AssumedValue:
        for a in self.entries:
            if a.key == key:
                return a
        raise KeyError(f"no assumption {key!r}; known: {', '.join(a.key for a in self.entries)}")

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """JSON-ready ``{key: {value, unit, why, thesis, where}}`` (the ``--json`` ``"assumptions"``)."""
        return {a.key: a.to_dict() for a in self.entries}

    def markdown(self) -> str:
        """Markdown table: key, value, unit, why, open in the thesis."""
        rows = ["| assumption | value | unit | why | the thesis leaves it open in |", "|---|---|---|---|---|"]
        for a in self.entries:
            rows.append(f"| `{a.key}` | {_text(a.value)} | {a.unit} | {a.why} | {a.thesis} |")
        return "\n".join(rows) + "\n"

    def summary(self, scenario: str = "thesis", duration: float = DEFAULT_DURATION) -> str:
        """One line naming the assumptions a run rests on (the ``scara-pin track`` header).

        Parameters
        ----------
        scenario : str
            The scenario's name; only ``"thesis"`` has its values spelled out.
        duration : float
            Simulated time of the run in [s].
        """
        traj = ThesisTrajectory()
        A, w, b = traj.amplitude, traj.omega, traj.rate
        bw = self["gains.fuzzy-ct.bandwidth"].value
        motion = (
            f"q_d = {A[0]:g} sin({w[0]:g} t) rad (joints 1-2), {b[2]:g} t m (joint 3)"
            if scenario == "thesis"
            else f"the {scenario} scenario's values"
        )
        return (
            f"assumed, not given by the thesis: {motion}; {duration:g} s, start {self['start_state'].value}; "
            f"control every {self['control_period'].value * 1e3:g} ms; fuzzy-ct gains G1-G9 from "
            f"ω = {bw['omega']:g} rad/s, ζ = {bw['zeta']:g}; membership shapes, consequents other "
            "than PS, plant masses/drives/friction/limits (scara_pin.report.assumptions; --json lists all)"
        )


def _text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (tuple, list)):
        return "(" + ", ".join(_text(v) for v in value) + ")"
    if isinstance(value, dict):
        return "; ".join(_entry(k, v) for k, v in value.items())
    return str(value)


def _entry(key: str, value: Any) -> str:
    """Return ``key = value`` of a table cell.

    An assumed quantity ``{symbol, value, unit, why}`` reads ``m1 = 4 kg (assumed: ...)``, its
    symbol in brackets where it differs from the key.
    """
    if not (isinstance(value, dict) and {"value", "unit"} <= value.keys()):
        return f"{key} = {_text(value)}"
    symbol = value.get("symbol", key)
    name = key if symbol == key else f"{key} ({symbol})"
    unit = "" if value["unit"] in ("", "-") else f" {value['unit']}"
    why = f" ({value['why']})" if value.get("why") else ""
    return f"{name} = {_text(value['value'])}{unit}{why}"


def _default(fn: Any, name: str) -> Any:
    """Return the default of parameter ``name`` of ``fn`` (the value the code really uses)."""
    return inspect.signature(fn).parameters[name].default


def _floats(x: Any) -> Any:
    """Plain floats (tuples → lists) for JSON."""
    if isinstance(x, (tuple, list)):
        return [float(v) for v in x]
    return float(x)


def _gains(g: FuzzyGains) -> dict[str, list[float]]:
    return {"G1,G3,G5": g.error.tolist(), "G2,G4,G6": g.rate.tolist(), "G7,G8,G9": g.output.tolist()}


_GAINS_OPEN = (
    "§4.2 (Fig. 4.3): G1, G3, G5 scale the errors, G2, G4, G6 their changes, G7-G9 the FLC "
    "outputs; no value is printed"
)


def _build() -> tuple[AssumedValue, ...]:
    traj = ThesisTrajectory()
    bw = FuzzyGains.from_bandwidth
    omega, zeta, er = _default(bw, "omega"), _default(bw, "zeta"), _default(bw, "error_range")
    fpd = FuzzyPD()
    ctpd_kp, ctpd_kd = _default(ComputedTorquePD.__init__, "kp"), _default(ComputedTorquePD.__init__, "kd")
    pid = (_default(PID.__init__, n) for n in ("kp", "ki", "kd"))
    consequents = dict(zip(THESIS_TERM_NAMES, THESIS_OUTPUT_CONSTANTS, strict=True))
    del consequents["PS"]
    entries = [
        AssumedValue(
            "scenario.amplitude",
            _floats(traj.amplitude),
            "rad, rad, m",
            "a large, smooth swing well inside the joint limits; the same on joints 1 and 2",
            "§1.5 and Fig. 4.4/4.6: 'sinusoidal' desired functions, the same for joints 1 and 2; "
            "no amplitude",
            "ThesisTrajectory.amplitude",
        ),
        AssumedValue(
            "scenario.frequency",
            _floats(traj.omega),
            "rad/s",
            "one period in 2π s, slow against the 25 rad/s loop",
            "§1.5, Fig. 4.4: 'Sinusoidal function was chosen'; no frequency, no time axis",
            "ThesisTrajectory.omega",
        ),
        AssumedValue(
            "scenario.ramp_rate",
            _floats(traj.rate),
            "rad/s, rad/s, m/s",
            "a 0.2 m stroke of the quill in 10 s",
            "§1.5, Fig. 4.8: 'a linear function was chosen' for joint 3; no slope",
            "ThesisTrajectory.rate",
        ),
        AssumedValue(
            "scenario.offset",
            _floats(traj.offset),
            "rad, rad, m",
            "q_d(0) = 0: the arm stretched out along x, quill at d3 = 0.3 m",
            "§1.5: no initial or mean position",
            "ThesisTrajectory.offset",
        ),
        AssumedValue(
            "duration",
            DEFAULT_DURATION,
            "s",
            "about 1.6 periods of the sinusoid",
            "Fig. 4.4-4.15 (plots not reproduced in the source): no time axis",
            "scara_pin.report.assumptions.DEFAULT_DURATION (scara-pin track --duration)",
        ),
        AssumedValue(
            "start_state",
            "at rest at q_d(0)",
            "-",
            "a robot switched on at rest: q = q_d(0), q̇ = 0 while q̇_d(0) = A ω + b; this velocity "
            "mismatch causes the largest error of the run",
            "§4.3: 'the tracking path from the initial position to the final position'; no initial state",
            "simulate(q0=None, v0=None), simulate_batch",
        ),
        AssumedValue(
            "control_period",
            float(Controller.period),
            "s",
            "1 kHz, a common servo rate; zero-order hold between samples",
            "§4.2: a Simulink model; no sample time or solver",
            "Controller.period",
        ),
        AssumedValue(
            "integration",
            {"integrator": _default(simulate, "integrator"), "dt": DEFAULT_DT},
            "-, s",
            "the engine's default scheme and step (see scara_pin.sim.simulation)",
            "§4.2: 'SIMULINK'; no solver or step size",
            "simulate(integrator=..., dt=...)",
        ),
        AssumedValue(
            "gains.fuzzy-ct.bandwidth",
            {"omega": float(omega), "zeta": float(zeta)},
            "rad/s, -",
            "critically damped small-signal error dynamics, 25× faster than the trajectory",
            _GAINS_OPEN,
            "FuzzyGains.from_bandwidth(omega, zeta)",
        ),
        AssumedValue(
            "gains.fuzzy-ct.error_range",
            _floats(er),
            "rad, rad, m",
            "an error this large saturates the universe [-90, 90] (G_e = 90 / error_range)",
            "§3.3.6.2(a): inputs 'scaled to some numbers in the interval [-90 90]'; no scale factor",
            "FuzzyGains.from_bandwidth(error_range)",
        ),
        AssumedValue(
            "gains.fuzzy-ct",
            _gains(FuzzyGains.from_bandwidth()),
            "1/rad (1/m), s/rad (s/m), rad/s² (m/s²)",
            "derived from the bandwidth and error range above",
            _GAINS_OPEN,
            "FuzzyGains.from_bandwidth()",
        ),
        AssumedValue(
            "gains.fuzzy-pd",
            _gains(fpd.gains),
            "1/rad (1/m), s/rad (s/m), N·m (N)",
            "model-free loop: ω = 15 rad/s, a rough inertia per joint as output scale",
            _GAINS_OPEN,
            "FuzzyPD()",
        ),
        AssumedValue(
            "gains.ct-pd",
            {"kp": _floats(ctpd_kp), "kd": _floats(ctpd_kd)},
            "1/s², 1/s",
            "the same small-signal error dynamics as fuzzy-ct (ω = 25 rad/s, ζ = 1): its linear twin",
            "§4.3: the thesis compares with published numbers only, it runs no baseline",
            "ComputedTorquePD()",
        ),
        AssumedValue(
            "gains.pid",
            dict(zip(("kp", "ki", "kd"), (_floats(v) for v in pid), strict=True)),
            "N·m/rad, N·m/(rad·s), N·m·s/rad (N/m, ... joint 3)",
            "hand-set decentralised PID with gravity feed-forward",
            "§1.3 mentions PID in refs. [1], [6]; the thesis runs none",
            "PID()",
        ),
        AssumedValue(
            "fis.membership_functions",
            "evenly spaced Ruspini triangles on [-90, 90], shoulders NL and PL (peaks -90, -45, 0, 45, 90)",
            "universe units",
            "the simplest partition matching five terms on [-90, 90]",
            "§3.3.6.2(a), Fig. 3.13/3.14: the figures are not reproduced in the source; App. B.1 is empty",
            "scara_pin.fuzzy.tsk.thesis_fis",
        ),
        AssumedValue(
            "fis.consequents",
            consequents,
            "universe units of the output",
            "symmetric and evenly spaced around the one printed value PS = 0.0431",
            "§3.3.6.2(b): only 'If (Error is PS) and (D-Error is ZE) then (Position = 0.0431)'; Fig. 3.15 "
            "missing",
            "scara_pin.fuzzy.tsk.THESIS_OUTPUT_CONSTANTS",
        ),
        AssumedValue(
            "fis.defuzzification",
            "weighted average of the rule consequents",
            "-",
            "the usual TSK defuzzifier",
            "§3.3.4 lists COG, MOM and weighted average without choosing",
            "scara_pin.fuzzy.tsk.TSKFis.evaluate",
        ),
        AssumedValue(
            "fis.output_reading",
            "acceleration correction u inside computed torque: τ = D(q)(q̈_d + u) + h + f + g",
            "rad/s², rad/s², m/s²",
            "the nonlinear-feedback block of Fig. 4.2 needs an acceleration; readings as a position or "
            "velocity correction are in scara_pin.control.readings",
            "§3.3.6.2(a): 'the FLC output is the position'; Fig. 4.2/4.3 show a nonlinear feedback",
            "FuzzyComputedTorque",
        ),
        AssumedValue(
            "fis.input_units",
            "errors scaled by G_e = 90 / error_range (not degrees)",
            "1/rad, 1/rad, 1/m",
            "uses the whole universe for errors of the size the loop sees; the degree reading is an option",
            "§3.3.6.2(a): the values 'indicate to the angle of rotation' (degrees?)",
            "FuzzyGains.from_bandwidth, scara_pin.control.readings",
        ),
        AssumedValue(
            "claim.units",
            ["rad", "rad", "m"],
            "-",
            "the natural SI units of the joint variables",
            "§4.3: the error 'is \"0.012\" at most'; no unit, no joint",
            "scara_pin.sim.metrics.REFERENCE_ERRORS",
        ),
        AssumedValue(
            "claim.window",
            {"whole_run": "0 ≤ t ≤ duration", "steady_from": float(STEADY_FROM)},
            "s",
            "report the whole run and, separately, t ≥ 1 s, after the start-up transient",
            "§4.3: 'from the initial position to the final position'; no window",
            "scara_pin.sim.metrics.STEADY_FROM",
        ),
        AssumedValue(
            "sensor_noise",
            0.0,
            "rad, rad, m",
            "ideal sensors by default (--noise adds Gaussian noise)",
            "ch. 4: no sensor model",
            "simulate(noise_std=None)",
        ),
    ]
    plant = {
        row.field: {"symbol": row.symbol, "value": row.value, "unit": row.unit, "why": row.source}
        for row in PARAMETER_ASSUMPTIONS
        if row.source.startswith("assumed")
    }
    entries.append(
        AssumedValue(
            "plant",
            plant,
            "see each field",
            "plausible for a 0.5 m + 0.5 m SCARA, and l1 = l2 aside every thesis typo visible",
            "Table 4.1 / A.1 give the kinematics only; eqs. (A.39)-(A.46) are symbolic",
            "scara_pin.thesis.parameters.ScaraParameters (table: scara_pin.thesis.parameters.ASSUMPTIONS)",
        )
    )
    return tuple(entries)


REGISTRY = AssumptionRegistry(_build())
"""Every value the thesis does not give (see the module docstring)."""
