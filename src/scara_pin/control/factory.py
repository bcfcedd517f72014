"""Controllers by name: :func:`make_controller` and the names it accepts.

Above :mod:`scara_pin.control.controllers` and :mod:`scara_pin.control.adaptive`, so that
neither needs the other.
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from ..core.exceptions import ParameterError
from ..fuzzy.tsk import TSKFis
from ..model.arm import Arm
from ..thesis.robot import Robot
from .adaptive import AdaptiveFuzzyComputedTorque, IntegralFuzzyComputedTorque, IntegralFuzzyPD
from .controllers import PID, ComputedTorquePD, Controller, FuzzyComputedTorque, FuzzyPD

__all__ = ["ARM_CONTROLLERS", "CONTROLLERS", "FUZZY_CONTROLLERS", "make_controller"]

CONTROLLERS = ("fuzzy-ct", "fuzzy-pd", "pid", "ct-pd", "fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive")
"""Names accepted by :func:`make_controller` and ``scara-pin track --controller``.

The last three are in :mod:`scara_pin.control.adaptive`: integral action and adaptive TSK."""

ARM_CONTROLLERS = ("fuzzy-ct", "fuzzy-pd", "pid", "ct-pd")
"""The names :func:`make_controller` accepts for any arm (the others need the thesis arm)."""

FUZZY_CONTROLLERS = ("fuzzy-ct", "fuzzy-pd", "fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive")
"""The names whose law contains a TSK system (``fis`` of :func:`make_controller`)."""


def make_controller(
    name: str, nominal: Arm, *, fis: TSKFis | None = None, effort_limit: ArrayLike | None = None
) -> Controller:
    """Build a controller by name with its default gains, using ``nominal`` where it needs one.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.
    nominal : Arm
        The controller's model of the arm (the integral and adaptive laws: the thesis arm only).
    fis : TSKFis, optional
        The TSK system of a fuzzy controller (default: the thesis FIS), e.g. one read by
        :func:`scara_pin.fuzzy.fis_import.load_fis`; the gains are scaled to its slope at 0.
    effort_limit : array_like, optional
        Actuator limits [N·m, N·m, N] for the anti-windup of the integral and adaptive loops;
        default ``nominal.effort_limit``.

    Raises
    ------
    ParameterError
        For an unknown name, a ``fis`` given to a controller without one, or an integral or
        adaptive law asked for an arm other than the thesis arm.
    """
    if fis is not None and name not in FUZZY_CONTROLLERS:
        raise ParameterError(
            f"controller {name!r} has no fuzzy system; a FIS needs one of {FUZZY_CONTROLLERS}"
        )
    limit = nominal.effort_limit if effort_limit is None else effort_limit
    if name in ("fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive"):
        if not isinstance(nominal, Robot):
            raise ParameterError(
                f"controller {name!r} is for the thesis arm; for this arm use {', '.join(ARM_CONTROLLERS)}"
            )
        if name == "fuzzy-ct-i":
            return IntegralFuzzyComputedTorque(nominal, limit, fis=fis)
        if name == "fuzzy-pd-i":
            return IntegralFuzzyPD(limit, fis=fis, gravity_nominal=nominal)
        return AdaptiveFuzzyComputedTorque(nominal, limit, fis=fis)
    if name == "fuzzy-ct":
        return FuzzyComputedTorque(nominal, fis=fis)
    if name == "fuzzy-pd":
        return FuzzyPD(fis=fis, gravity_nominal=nominal)
    if name == "pid":
        return PID(gravity_nominal=nominal)
    if name == "ct-pd":
        return ComputedTorquePD(nominal)
    raise ParameterError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)}")
