"""Safe reading of URDF files, and the two independent parsers: yourdfpy and Pinocchio.

Untrusted URDFs are checked before either parser sees them: the text must be well-formed
XML (yourdfpy would otherwise "recover" a broken file into an empty robot) and must not
declare a DOCTYPE or entities (with lxml < 6.1 yourdfpy's fallback parse resolves external
entities, an XXE hole). Pinocchio prints its URDF parse errors on the C++ stderr and raises
a bare ``ValueError``; :func:`pinocchio_model` captures that text into the error message.
"""

from __future__ import annotations

import io
import os
import re
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from os import PathLike
from pathlib import Path
from typing import Any

from lxml import etree

from .exceptions import URDFError, URDFNotFoundError

__all__ = ["parse_xml", "pinocchio_model", "pinocchio_visual_model", "read_urdf", "yourdfpy_robot"]

_DTD_MARKERS = re.compile(rb"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)


def read_urdf(path: str | PathLike[str]) -> str:
    """Read a URDF file and return its text after the safety checks of :func:`parse_xml`.

    Raises
    ------
    URDFNotFoundError
        If ``path`` is not a readable file.
    URDFError
        If the file is not UTF-8, not well-formed XML, declares a DOCTYPE or entities, or its
        root element is not ``<robot>``.
    """
    p = Path(path)
    if not p.is_file():
        raise URDFNotFoundError(f"URDF file not found: '{p}'. Pass the path of an existing .urdf file.")
    try:
        data = p.read_bytes()
    except OSError as e:
        raise URDFNotFoundError(f"cannot read URDF file '{p}': {e.strerror}") from e
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise URDFError(
            f"URDF file '{p}' is not UTF-8 text ({e.reason} at byte {e.start}); Pinocchio's parser "
            "reads UTF-8 only: re-save the file as UTF-8"
        ) from e
    parse_xml(data, source=str(p))
    return text


def parse_xml(data: bytes | str, *, source: str = "<string>") -> Any:
    """Parse URDF text strictly and return the lxml root element.

    DOCTYPE and entity declarations are rejected before parsing and never resolved; the
    parser itself also has entity resolution, DTD loading and network access switched off.

    Raises
    ------
    URDFError
        On a DOCTYPE/entity declaration, malformed XML, or a root that is not ``<robot>``.
    """
    raw = data.encode("utf-8") if isinstance(data, str) else data
    if _DTD_MARKERS.search(raw):
        raise URDFError(
            f"URDF '{source}' declares a DOCTYPE or an entity; scara_pin never resolves them "
            "(XML external-entity risk). Remove the <!DOCTYPE ...>/<!ENTITY ...> lines."
        )
    parser = etree.XMLParser(
        resolve_entities=False,
        load_dtd=False,
        no_network=True,
        dtd_validation=False,
        huge_tree=False,
    )
    try:
        root = etree.fromstring(raw, parser=parser)
    except etree.XMLSyntaxError as e:
        raise URDFError(f"URDF '{source}' is not well-formed XML: {e}") from e
    if etree.QName(root).localname != "robot":
        raise URDFError(f"URDF '{source}' has root element <{root.tag}>; a URDF's root must be <robot>")
    return root


def yourdfpy_robot(text: str, *, mesh_dir: str = "") -> Any:
    """Load checked URDF text with yourdfpy (scene graph for FK, meshes not loaded).

    Raises
    ------
    URDFError
        If yourdfpy rejects the document.
    """
    import yourdfpy

    try:
        return yourdfpy.URDF.load(
            io.BytesIO(text.encode("utf-8")),
            build_scene_graph=True,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
            mesh_dir=mesh_dir,
        )
    except Exception as e:  # yourdfpy raises assorted built-ins on bad documents
        raise URDFError(f"yourdfpy could not load the URDF: {type(e).__name__}: {e}") from e


@contextmanager
def _captured_stderr() -> Iterator[io.StringIO]:
    """Capture what C++ code writes on file descriptor 2 while the block runs."""
    sink = io.StringIO()
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield sink
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            sink.write(tmp.read().decode("utf-8", errors="replace"))


def _pinocchio_call(build: Callable[[], Any], what: str) -> Any:
    """Run a Pinocchio parser; on failure raise URDFError with what it printed on stderr."""
    with _captured_stderr() as err:
        try:
            out = build()
        except (ValueError, RuntimeError) as e:
            failure: Exception | None = e
        else:
            failure = None
    if failure is not None:
        detail = err.getvalue().strip()
        raise URDFError(f"{what}: {failure}" + (f"\nparser said: {detail}" if detail else "")) from failure
    return out


def pinocchio_model(text: str, *, source: str = "<string>") -> Any:
    """Build a ``pinocchio.Model`` from checked URDF text.

    Raises
    ------
    URDFError
        If Pinocchio's parser rejects the text; its stderr detail is in the message.
    """
    import pinocchio as pin

    return _pinocchio_call(lambda: pin.buildModelFromXML(text), f"Pinocchio rejected URDF '{source}'")


def pinocchio_visual_model(model: Any, text: str, *, package_dirs: list[str] | None = None) -> Any:
    """Build the visual ``pinocchio.GeometryModel`` of checked URDF text.

    Raises
    ------
    URDFError
        If Pinocchio cannot build the geometry (e.g. a mesh file it cannot find).
    """
    import pinocchio as pin

    return _pinocchio_call(
        lambda: pin.buildGeomFromUrdfString(
            model, text, pin.GeometryType.VISUAL, package_dirs=package_dirs or []
        ),
        "Pinocchio could not build the visual model",
    )
