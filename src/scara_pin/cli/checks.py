"""Checks of command-line input made before a run, shared by the thesis-arm and any-arm commands.

Option values: :func:`_number` and :func:`_integer` (argparse types, so that a bad value is
refused naming the option typed); options that do not apply to a run: :class:`_Given` records
which options were typed (the parser's default action), :func:`_refuse` refuses them; outputs:
:func:`_output` (the rule of every command: an output's folder must exist, none is created).
"""

from __future__ import annotations

import argparse
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..core.exceptions import OutputPathError, ParameterError

__all__: list[str] = []


def _number(
    what: str, unit: str, *, low: float | None = None, high: float | None = None, strict: bool = False
) -> Callable[[str], float]:
    """Return an argparse type: a finite number within [low, high] (``strict``: above ``low``)."""
    rng = (
        " and ".join(
            r
            for r in (
                None if low is None else f"{'>' if strict else '>='} {low:g}",
                None if high is None else f"<= {high:g}",
            )
            if r
        )
        or "finite"
    )

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number; give {what} in [{unit}]") from None
        low_bad = low is not None and (value <= low if strict else value < low)
        if value != value or abs(value) == float("inf") or low_bad or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"{text} is out of range: {what} must be {rng} [{unit}]")
        return value

    return parse


def _integer(what: str, low: int, high: int | None = None) -> Callable[[str], int]:
    """Return an argparse type: an integer within [low, high]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer ({what})") from None
        if value < low or (high is not None and value > high):
            top = f" and <= {high}" if high is not None else ""
            raise argparse.ArgumentTypeError(f"{value} is out of range: {what} must be >= {low}{top}")
        return value

    return parse


class _Given(argparse.Action):
    """Argparse's ``store`` action that also records the option as typed (read by :func:`_given`).

    A typed option is told from one left at its default even when the value is the default's.
    """

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: str | Sequence[Any] | None,
        option_string: str | None = None,
    ) -> None:
        setattr(namespace, self.dest, values)
        namespace.given = getattr(namespace, "given", frozenset()) | {self.dest}


def _given(args: argparse.Namespace, *options: str) -> list[str]:
    """Return those of ``options`` (``"--mass-error"``, ...) that were typed on the command line."""
    typed: frozenset[str] = getattr(args, "given", frozenset())
    return [o for o in options if o.lstrip("-").replace("-", "_") in typed]


def _refuse(args: argparse.Namespace, options: Sequence[str], why: str) -> None:
    """Refuse the first of ``options`` typed: it does not apply to this run (``why``: why, and what to do).

    Raises
    ------
    ParameterError
        ``"{option} {why}"`` for the first typed option.
    """
    typed = _given(args, *options)
    if typed:
        raise ParameterError(f"{typed[0]} {why}")


def _output(option: str, path: str, suffixes: Sequence[str], what: str) -> None:
    """Fail before a run when ``path`` cannot be written: wrong suffix, no such or unwritable folder.

    The rule of every command's output files: the folder must exist (it is never created).
    """
    from ..sim.result import check_output_path

    try:  # not a path, a NUL, a name too long, a directory, another suffix
        p = check_output_path(path, tuple(suffixes), what)
    except OutputPathError as e:
        raise ParameterError(f"{option}: {e}") from e
    folder = _folder(option, path)
    if not os.access(folder, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ParameterError(f"{option} {path}: not writable; choose another path")
    try:  # the folder's permissions are not the whole story (/proc, a read-only mount, root): try it
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".scara-pin-probe-"):
            pass
    except OSError as e:
        raise ParameterError(
            f"{option} {path}: cannot write in '{folder}' ({e.strerror or e}); choose another path"
        ) from e


def _folder(option: str, path: str) -> Path:
    """Return the folder of output ``path``; it must exist (no command creates an output's folder)."""
    folder = Path(path).parent  # Path("out.png").parent is Path(".")
    if not folder.is_dir():
        raise ParameterError(f"{option} {path}: folder '{folder}' does not exist; create it first")
    return folder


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
