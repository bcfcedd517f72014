"""Checks of command-line input made before a run, shared by the thesis-arm and any-arm commands."""

from __future__ import annotations

import argparse
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..core.exceptions import ParameterError

__all__: list[str] = []


def _output(option: str, path: str, suffixes: Sequence[str], what: str) -> None:
    """Fail before a run when ``path`` cannot be written: wrong suffix, no such or unwritable folder."""
    p = Path(path)
    if p.is_dir():
        raise ParameterError(f"{option} {path}: is a directory; give a file name")
    if p.suffix.lower() not in suffixes:
        raise ParameterError(
            f"{option} {path}: {what} cannot be a '{p.suffix}' file; use one of {', '.join(suffixes)}"
        )
    folder = p.parent  # Path("out.png").parent is Path(".")
    if not folder.is_dir():
        raise ParameterError(f"{option} {path}: folder '{folder}' does not exist; create it first")
    if not os.access(folder, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ParameterError(f"{option} {path}: not writable; choose another path")
    try:  # the folder's permissions are not the whole story (/proc, a read-only mount, root): try it
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".scara-pin-probe-"):
            pass
    except OSError as e:
        raise ParameterError(
            f"{option} {path}: cannot write in '{folder}' ({e.strerror or e}); choose another path"
        ) from e


def _check_static_load(plant: Any, trajectory: Any, args: argparse.Namespace) -> None:
    """Refuse a plant whose gravity load along the desired path exceeds an effort limit.

    Holding the arm still on the path takes at least g(q) (the RNEA at rest); a joint whose
    |g_i(q)| exceeds its effort limit can never follow, whatever the controller.
    """
    import numpy as np

    from ..report.tables import joint_units

    t = np.linspace(0.0, args.duration, 201)
    load = np.abs(plant.gravity(trajectory(t)[0])).max(axis=0)
    limit = plant.effort_limit
    over = [i for i in range(load.size) if load[i] > limit[i]]
    if not over:
        return
    units = joint_units(plant)
    parts = "; ".join(
        f"{plant.joint_names[i]} {load[i]:.4g} {units[i].effort} > limit {limit[i]:.4g} {units[i].effort}"
        for i in over
    )
    p = plant.params
    hint = ""
    if args.payload > 0 and over == [2] and hasattr(p, "m3"):  # the thesis arm
        most = limit[2] / p.g0 - (p.m3 - args.payload)
        hint = f"; --payload must be < {most:.3g} kg for this arm"
    raise ParameterError(
        f"--payload {args.payload:g} kg, --mass-error {args.mass_error:g}: the plant's gravity load "
        f"exceeds the effort limit ({parts}): the arm cannot hold this load{hint}"
    )
