"""The joint friction law, defined once (thesis eq. A.45, corrected).

Every part of the package that needs friction — the Pinocchio :class:`~scara_pin.thesis.robot.Robot`,
the corrected closed form, the controllers' models and the simulated plant — calls
:func:`joint_friction`. The arm-side coefficients of the thesis arm come from
:func:`arm_side_coefficients`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["arm_side_coefficients", "joint_friction"]

Array = NDArray[np.float64]


def joint_friction(v: Array, viscous: Array, coulomb: Array, direction: Array | None = None) -> Array:
    """Friction efforts f = F_v q̇ + F_c s in [N·m, N·m, N] (thesis eq. A.45, corrected).

    Parameters
    ----------
    v : ndarray, shape (..., n)
        Joint velocities in [rad/s, rad/s, m/s].
    viscous, coulomb : ndarray, shape (n,) or broadcastable
        Arm-side viscous coefficients F_v = N² f_v in [N·m·s/rad, N·m·s/rad, N·s/m] and dry
        friction levels F_c = N f_c in [N·m, N·m, N].
    direction : ndarray, optional
        The sign s of the dry term. ``None`` uses s = sign(q̇) (so s = 0 at rest, the value of
        the set-valued law that the controllers' models use); the simulated plant passes the
        slip direction of each joint (±1) and 0 for a stuck joint, whose dry friction is the
        holding force computed by :mod:`scara_pin.sim.plant`.

    Returns
    -------
    ndarray, shape of ``v``
    """
    s = np.sign(v) if direction is None else direction
    out: Array = viscous * v + coulomb * s
    return out


def arm_side_coefficients(
    gear_ratio: ArrayLike, viscous_motor: ArrayLike, coulomb_motor: ArrayLike, *, printed: bool = False
) -> tuple[Array, Array]:
    """Arm-side friction coefficients from motor-side ones through a drive of ratio N.

    Corrected (thesis eq. A.45, erratum ``A.45-coulomb``): F_v = N² f_v, F_c = N f_c — a
    torque is multiplied by N once, a velocity-proportional one twice. As printed: F_c = N² f_c.

    Parameters
    ----------
    gear_ratio : array_like, shape (n,)
        Drive ratios N [-] (rad/m for a ball screw).
    viscous_motor, coulomb_motor : array_like, shape (n,)
        Motor-side f_v in [N·m·s/rad] and f_c in [N·m].
    printed : bool
        Use the thesis's printed form.

    Returns
    -------
    viscous, coulomb : ndarray, shape (n,)
        Read-only arrays.
    """
    n = np.asarray(gear_ratio, dtype=np.float64)
    viscous = n**2 * np.asarray(viscous_motor, dtype=np.float64)
    coulomb = (n**2 if printed else n) * np.asarray(coulomb_motor, dtype=np.float64)
    viscous.setflags(write=False)
    coulomb.setflags(write=False)
    return viscous, coulomb
