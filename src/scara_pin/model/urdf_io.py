"""Safe reading of URDF files, and the two independent parsers: yourdfpy and Pinocchio.

Untrusted URDFs are checked before either parser sees them, by parsing, not by pattern: the
bytes are parsed by lxml with entity resolution, DTD loading and network access switched off,
and the *parsed* document is then refused if it declares a DOCTYPE or entities (with lxml < 6.1
yourdfpy's fallback parse resolves external entities, an XXE hole), if its encoding is not
UTF-8 (or its ASCII subset; UTF-7 and UTF-16 documents are refused whatever they contain), or
if it is larger than the limits ``urdf_bytes``, ``urdf_elements``, ``urdf_links``, ``urdf_joints``
(:mod:`scara_pin.core.limits`) — all before a model is built. A malformed document is an error
(yourdfpy would otherwise "recover" a broken file into an empty robot).

Pinocchio's URDF parser prints its diagnostics on the C++ stderr and may carry on: it drops an
``<inertial>`` it cannot read (``<mass value=" 3.0 "/>``, a missing ``ixx``, ``iyy="nan"``)
and builds the link with zero mass. :func:`pinocchio_model` captures that text and treats any
diagnostic as an error. :func:`check_parsers_agree` then compares the model Pinocchio built
with what yourdfpy read from the same text (every mass, centre of mass, inertia, joint origin,
axis and limit), and :func:`inertia_problems` checks that every inertia is physically valid.
"""

from __future__ import annotations

import io
import math
import os
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from lxml import etree

from ..core.exceptions import URDFError, URDFNotFoundError
from ..core.limits import check_limit

__all__ = [
    "ACCEPTED_ENCODINGS",
    "AGREEMENT_RTOL",
    "check_parsers_agree",
    "checked_models",
    "inertia_problems",
    "mesh_files",
    "parse_xml",
    "pinocchio_model",
    "pinocchio_visual_model",
    "read_urdf",
    "yourdfpy_robot",
]

ACCEPTED_ENCODINGS = ("UTF-8", "US-ASCII", "ASCII")
"""Document encodings accepted (as lxml reports them): Pinocchio's parser reads UTF-8 only."""

AGREEMENT_RTOL = 1e-9
"""Relative tolerance (on max(1, |value|)) of :func:`check_parsers_agree` and of the inertia checks."""


def read_urdf(path: str | PathLike[str]) -> str:
    """Read a URDF file and return its text after the safety checks of :func:`parse_xml`.

    Raises
    ------
    URDFNotFoundError
        If ``path`` is not a readable file.
    URDFError
        If the file is too large, not UTF-8, not well-formed XML, declares a DOCTYPE or
        entities, has too many elements or links, or its root element is not ``<robot>``.
    LimitExceededError
        If it exceeds ``urdf_bytes``, ``urdf_elements``, ``urdf_links`` or ``urdf_joints``.
    """
    if not isinstance(path, (str, PathLike)):
        raise URDFNotFoundError(f"a URDF path must be a str or path-like, got {type(path).__name__}")
    p = Path(path)
    if not p.is_file():
        raise URDFNotFoundError(f"URDF file not found: '{p}'. Pass the path of an existing .urdf file.")
    try:
        check_limit("urdf_bytes", p.stat().st_size, f"URDF file '{p}'")
        data = p.read_bytes()
    except OSError as e:
        raise URDFNotFoundError(f"cannot read URDF file '{p}': {e.strerror}") from e
    parse_xml(data, source=str(p))
    return data.decode("utf-8")


def _recovered(raw: bytes) -> Any:
    """Return the document lxml recovers from malformed bytes (DTDs, entities and network off)."""
    parser = etree.XMLParser(recover=True, resolve_entities=False, load_dtd=False, no_network=True)
    try:
        return etree.fromstring(raw, parser=parser)
    except (etree.XMLSyntaxError, ValueError):
        return None


def _refuse_doctype(root: Any, source: str) -> None:
    """Raise URDFError if the parsed document has a DOCTYPE, a DTD, or is empty."""
    if root is None:
        raise URDFError(f"URDF '{source}' is empty")
    info = root.getroottree().docinfo
    if info.doctype or info.internalDTD is not None or info.externalDTD is not None:
        raise URDFError(
            f"URDF '{source}' declares a DOCTYPE or an entity ({info.doctype or 'a DTD'}); scara_pin "
            "never reads DTDs or entities (XML external-entity risk). Remove the <!DOCTYPE ...> block."
        )


def _require_utf8(raw: bytes, source: str) -> None:
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise URDFError(
            f"URDF '{source}' is not UTF-8 text ({e.reason} at byte {e.start}); Pinocchio's parser "
            "reads UTF-8 only: re-save the file as UTF-8"
        ) from e


def parse_xml(data: bytes | str, *, source: str = "<string>") -> Any:
    """Parse URDF text strictly and return the lxml root element.

    The document is parsed with entity resolution, DTD loading and network access off; the
    parsed document must then have no DOCTYPE and no entity, an encoding in
    :data:`ACCEPTED_ENCODINGS`, and at most ``urdf_elements`` elements, ``urdf_links`` links and
    ``urdf_joints`` moving joints.

    Raises
    ------
    URDFError
        On a DOCTYPE/entity declaration, another encoding, malformed XML, or a root that is not
        ``<robot>``.
    LimitExceededError
        If the text exceeds ``urdf_bytes``, ``urdf_elements``, ``urdf_links`` or ``urdf_joints``.
    """
    if isinstance(data, str):
        raw = data.encode("utf-8")
    elif isinstance(data, bytes):
        raw = data
    else:
        raise URDFError(f"URDF '{source}': expected text (str or bytes), got {type(data).__name__}")
    check_limit("urdf_bytes", len(raw), f"URDF '{source}'")
    parser = etree.XMLParser(
        resolve_entities=False,
        load_dtd=False,
        no_network=True,
        dtd_validation=False,
        huge_tree=False,
    )
    try:
        root = etree.fromstring(raw, parser=parser)
    except (etree.XMLSyntaxError, ValueError) as e:  # ValueError: e.g. unknown encoding
        recovered = _recovered(raw)
        if recovered is not None:  # a DTD's undeclared entities fail strict parsing: say why
            _refuse_doctype(recovered, source)
        _require_utf8(raw, source)
        raise URDFError(f"URDF '{source}' is not well-formed XML: {e}") from e
    _refuse_doctype(root, source)
    info = root.getroottree().docinfo
    encoding = (info.encoding or "UTF-8").upper()
    if encoding not in ACCEPTED_ENCODINGS:
        raise URDFError(
            f"URDF '{source}' is encoded as {encoding}; Pinocchio's parser reads UTF-8 only: "
            "re-save the file as UTF-8 (and fix its <?xml encoding=...?> declaration)"
        )
    _require_utf8(raw, source)
    entity = next(root.iter(etree.Entity), None)
    if entity is not None:
        raise URDFError(
            f"URDF '{source}' uses the entity {entity.text}; scara_pin never resolves entities: "
            "write the text out instead"
        )
    check_limit("urdf_elements", int(root.xpath("count(//*)")), f"URDF '{source}'")
    if etree.QName(root).localname != "robot":
        raise URDFError(f"URDF '{source}' has root element <{root.tag}>; a URDF's root must be <robot>")
    check_limit("urdf_links", int(root.xpath("count(/robot/link)")), f"URDF '{source}'")
    check_limit("urdf_joints", int(root.xpath("count(/robot/joint[@type!='fixed'])")), f"URDF '{source}'")
    return root


def yourdfpy_robot(text: str, *, mesh_dir: str = "") -> Any:
    """Load checked URDF text with yourdfpy (scene graph for FK, meshes not loaded).

    Raises
    ------
    URDFError
        If yourdfpy rejects the document.
    """
    import yourdfpy

    parse_xml(text)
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
    """Run a Pinocchio parser; raise URDFError if it fails or prints any diagnostic on stderr."""
    with _captured_stderr() as err:
        try:
            out = build()
        except (ValueError, RuntimeError) as e:
            failure: Exception | None = e
        else:
            failure = None
    detail = err.getvalue().strip()
    if failure is not None:
        raise URDFError(f"{what}: {failure}" + (f"\nparser said: {detail}" if detail else "")) from failure
    if detail:
        raise URDFError(
            f"{what}: its URDF parser reported problems (it drops what it cannot read, e.g. builds "
            f"a link without its inertia, so the model would be wrong); fix them:\n{detail}"
        )
    return out


def pinocchio_model(text: str, *, source: str = "<string>") -> Any:
    """Build a ``pinocchio.Model`` from checked URDF text.

    Raises
    ------
    URDFError
        If Pinocchio's parser rejects the text; its stderr detail is in the message.
    """
    import pinocchio as pin

    parse_xml(text, source=source)
    return _pinocchio_call(lambda: pin.buildModelFromXML(text), f"Pinocchio rejected URDF '{source}'")


def mesh_files(text: str, package_dirs: Sequence[str]) -> list[str]:
    """Real paths of the mesh files the ``<visual>`` elements of URDF text name and that exist.

    Looked up as Pinocchio does: ``package://NAME/rest`` as ``DIR/NAME/rest`` in each of
    ``package_dirs``, ``file://`` and absolute paths as they are, relative ones in each of
    ``package_dirs``; the first that exists, each file once.
    """
    found: dict[str, None] = {}
    for visual in parse_xml(text).iter("visual"):
        for mesh in visual.iter("mesh"):
            name = str(mesh.get("filename") or "")
            if name.startswith("package://"):  # NAME/rest, looked up in the package folders
                name = name[len("package://") :]
            elif name.startswith("file://"):
                name = name[len("file://") :]
            candidates = [name] if os.path.isabs(name) else [os.path.join(d, name) for d in package_dirs]
            real = next((os.path.realpath(c) for c in candidates if os.path.isfile(c)), None)
            if real is not None:
                found[real] = None
    return list(found)


def pinocchio_visual_model(model: Any, text: str, *, package_dirs: list[str] | None = None) -> Any:
    """Build the visual ``pinocchio.GeometryModel`` of checked URDF text.

    Raises
    ------
    URDFError
        If Pinocchio cannot build the geometry (e.g. a mesh file it cannot find).
    LimitExceededError
        If the mesh files the visuals name exceed the limit ``mesh_bytes`` (checked before
        Pinocchio reads them).
    """
    import pinocchio as pin

    files = mesh_files(text, package_dirs or [])
    size = sum(os.path.getsize(f) for f in files)
    check_limit("mesh_bytes", size, f"the {len(files)} mesh files of the URDF's visuals")
    return _pinocchio_call(
        lambda: pin.buildGeomFromUrdfString(
            model, text, pin.GeometryType.VISUAL, package_dirs=package_dirs or []
        ),
        "Pinocchio could not build the visual model",
    )


def _origin(T: Any) -> np.ndarray:
    return np.eye(4) if T is None else np.asarray(T, dtype=np.float64)


def _close(a: Any, b: Any) -> bool:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return bool(np.all(np.abs(a - b) <= AGREEMENT_RTOL * np.maximum(1.0, np.abs(b))))


def _fmt(x: Any) -> str:
    return str(np.round(np.asarray(x, dtype=np.float64), 12).tolist())


def inertia_problems(robot: Any) -> list[str]:
    """Physically invalid inertials of a yourdfpy robot (``URDF.robot``), one message each.

    A valid inertial has a finite mass >= 0, a finite origin, and a finite symmetric inertia
    whose principal moments are >= 0 and satisfy the triangle inequality I1 + I2 >= I3 (a
    rigid body's mass distribution, eigenvalues of its rotational inertia); a body without mass
    has no inertia. Principal moments of zero (a slender rod about its axis, a point mass: the
    thesis idealisations, eqs. A.39-A.41) are accepted as the limits of physical bodies.
    """
    problems = []
    for link in robot.links:
        inertial = link.inertial
        if inertial is None:
            continue
        where = f"link '{link.name}' <inertial>"
        mass = math.nan if inertial.mass is None else float(inertial.mass)
        if not (math.isfinite(mass) and mass >= 0.0):
            problems.append(f"{where}: mass must be a finite number >= 0 kg, got {mass!r}")
        if not np.all(np.isfinite(_origin(inertial.origin))):
            problems.append(f"{where}: <origin> must be finite")
        inertia = np.asarray(inertial.inertia if inertial.inertia is not None else np.zeros((3, 3)), float)
        if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
            problems.append(f"{where}: every ixx..izz must be a finite number, got {_fmt(inertia)}")
            continue
        scale = max(float(np.abs(inertia).max()), 1e-300)
        tol = AGREEMENT_RTOL * scale
        if np.abs(inertia - inertia.T).max() > tol:
            problems.append(f"{where}: the inertia is not symmetric: {_fmt(inertia)}")
            continue
        moments = np.linalg.eigvalsh(inertia)
        if moments[0] < -tol:
            problems.append(
                f"{where}: the inertia is not positive (semi-)definite, principal moments "
                f"{_fmt(moments)} kg m^2; every principal moment of a body is >= 0"
            )
        elif moments[0] + moments[1] < moments[2] - tol:
            problems.append(
                f"{where}: principal moments {_fmt(moments)} kg m^2 violate the triangle inequality "
                "I1 + I2 >= I3 that every rigid body satisfies"
            )
        elif math.isfinite(mass) and mass == 0.0 and moments[2] > 0.0:
            problems.append(f"{where}: a body of zero mass has rotational inertia {_fmt(moments)} kg m^2")
    return problems


def _world_links(robot: Any) -> dict[str, np.ndarray]:
    """World placement of every link at the zero configuration, from yourdfpy's joint origins."""
    by_child = {j.child: j for j in robot.joints}
    out: dict[str, np.ndarray] = {}
    for link in robot.links:
        path: list[Any] = []
        name = link.name
        while name not in out and name in by_child and len(path) <= len(by_child):
            path.append(by_child[name])
            name = by_child[name].parent
        T = out.get(name, np.eye(4))
        out.setdefault(name, T)
        for joint in reversed(path):  # from the known ancestor down to the link
            T = T @ _origin(joint.origin)
            out[joint.child] = T
    return out


def check_parsers_agree(model: Any, robot: Any, *, source: str = "<string>") -> None:
    """Refuse a URDF whose Pinocchio model differs from what yourdfpy read from the same text.

    Compared (at the zero configuration, in the base frame): every link's placement (hence every
    joint origin, fixed joints included), every moving joint's axis and its position, velocity
    and effort limits, and every body's mass, centre of mass and rotational inertia (links
    rigidly attached by fixed joints summed, as Pinocchio merges them). Inertials must also be
    physically valid (:func:`inertia_problems`).

    Parameters
    ----------
    model : pinocchio.Model
        Built from the text by :func:`pinocchio_model`.
    robot : yourdfpy.URDF
        Loaded from the same text by :func:`yourdfpy_robot`.
    source : str
        Name of the URDF, for the message.

    Raises
    ------
    URDFError
        Listing every disagreement with the element and field named.
    """
    import pinocchio as pin

    ydf = robot.robot
    problems = inertia_problems(ydf)
    world = _world_links(ydf)
    data = model.createData()
    q0 = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q0)
    # Each element access of Pinocchio's vectors costs O(size) in Python: copy each once.
    names, oMf, oMi = list(model.names), list(data.oMf), list(data.oMi)
    inertias, joint_models, joint_data = list(model.inertias), list(model.joints), list(data.joints)
    limits = {
        "velocity": np.array(model.velocityLimit),
        "effort": np.array(model.effortLimit),
        "lower": np.array(model.lowerPositionLimit),
        "upper": np.array(model.upperPositionLimit),
    }
    bodies = {
        f.name: (k, int(f.parentJoint)) for k, f in enumerate(model.frames) if f.type == pin.FrameType.BODY
    }
    for link, T in world.items():
        if link not in bodies:
            problems.append(f"link '{link}': Pinocchio built no body frame for it")
            continue
        M = oMf[bodies[link][0]].homogeneous
        if not _close(M, T):
            problems.append(
                f"link '{link}' placement (joint <origin> xyz/rpy): Pinocchio {_fmt(M)}, yourdfpy {_fmt(T)}"
            )
    joints = {j.name: j for j in ydf.joints}
    members_of: dict[int, list[Any]] = {}  # Pinocchio joint index → links of its body, with inertia
    for lk in ydf.links:
        if lk.name in bodies and lk.inertial is not None:
            members_of.setdefault(bodies[lk.name][1], []).append(lk)
    for idx in range(1, model.njoints):
        name = names[idx]
        j = joints.get(name)
        if j is None:
            problems.append(f"joint '{name}': Pinocchio built it, yourdfpy read no such joint")
            continue
        R = world[j.child][:3, :3]
        axis = np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), dtype=np.float64)
        norm = float(np.linalg.norm(axis))
        if not (math.isfinite(norm) and norm > 0.0):
            problems.append(f"joint '{name}' <axis xyz>: {_fmt(axis)} is not a direction")
            continue
        S = np.asarray(joint_data[idx].S, dtype=np.float64).reshape(6, -1)[:, 0]
        motion = S[3:] if j.type in ("revolute", "continuous") else S[:3]
        if not _close(oMi[idx].rotation @ motion, R @ axis / norm):
            problems.append(
                f"joint '{name}' <axis xyz>: Pinocchio {_fmt(oMi[idx].rotation @ motion)}, "
                f"yourdfpy {_fmt(R @ axis / norm)} (base frame)"
            )
        lim, jm = j.limit, joint_models[idx]
        if lim is not None:
            fields = {"velocity": jm.idx_v, "effort": jm.idx_v}
            if j.type != "continuous":
                fields |= {"lower": jm.idx_q, "upper": jm.idx_q}
            for field, k in fields.items():
                read, values = getattr(lim, field), limits[field]
                if read is not None and not _close(values[k], float(read)):
                    problems.append(
                        f"joint '{name}' <limit {field}>: Pinocchio {values[k]!r}, yourdfpy {float(read)!r}"
                    )
    for idx in range(1, model.njoints):
        members = members_of.get(idx, [])
        mass, first, second = 0.0, np.zeros(3), np.zeros((3, 3))
        frame = np.linalg.inv(oMi[idx].homogeneous)
        for lk in members:
            m = float(lk.inertial.mass or 0.0)
            T = frame @ world[lk.name] @ _origin(lk.inertial.origin)
            c, Rc = T[:3, 3], T[:3, :3]
            inertia = lk.inertial.inertia if lk.inertial.inertia is not None else np.zeros((3, 3))
            Ic = Rc @ np.asarray(inertia, dtype=np.float64) @ Rc.T
            mass, first = mass + m, first + m * c
            second = second + Ic + m * (c @ c * np.eye(3) - np.outer(c, c))  # about the joint origin
        inertia_pin = inertias[idx]
        what = f"body of joint '{names[idx]}' (links {[lk.name for lk in members]})"
        if not _close(inertia_pin.mass, mass):
            problems.append(f"{what} <mass>: Pinocchio {inertia_pin.mass!r} kg, yourdfpy {mass!r} kg")
            continue
        if mass > 0.0:
            com = first / mass
            about_com = second - mass * (com @ com * np.eye(3) - np.outer(com, com))
            if not _close(inertia_pin.lever, com):
                problems.append(
                    f"{what} centre of mass (<inertial><origin>): Pinocchio {_fmt(inertia_pin.lever)}, "
                    f"yourdfpy {_fmt(com)}"
                )
            elif not _close(inertia_pin.inertia, about_com):
                problems.append(
                    f"{what} <inertia>: Pinocchio {_fmt(inertia_pin.inertia)}, yourdfpy {_fmt(about_com)}"
                )
    if problems:
        lines = "\n".join(f"  - {p}" for p in problems)
        raise URDFError(
            f"URDF '{source}': Pinocchio's model and yourdfpy's reading disagree or are not "
            f"physical; the dynamics would be wrong:\n{lines}"
        )


def checked_models(text: str, *, source: str = "<string>") -> tuple[Any, Any]:
    """Build both parsers' views of checked URDF text and refuse any disagreement.

    Returns
    -------
    tuple
        ``(pinocchio.Model, yourdfpy.URDF)``, after :func:`check_parsers_agree`.

    Raises
    ------
    URDFError
        If either parser rejects the text, Pinocchio prints a diagnostic, the two disagree, or
        an inertia is not physical.
    """
    model = pinocchio_model(text, source=source)
    robot = yourdfpy_robot(text)
    check_parsers_agree(model, robot, source=source)
    return model, robot
