"""Property-based fuzzing of every entry point that reads user data (issue 16).

Hypothesis mutates the shipped URDF, saved results, sweep chunks and manifests, sweep specs and
joint arrays, and checks the contract on each input: a typed error (a ``ScaraPinError``) or a
valid result; never another exception, never a hang (a per-example deadline), never a NaN in a
result, never a lost file. Seeded (``derandomize=True``: the same inputs on every run), bounded
(``max_examples``), about a minute in all; the number of inputs tried is printed at the end of
the session (``tests/conftest.py``).
"""

from __future__ import annotations

import json
import re
from collections import Counter
from collections.abc import Callable
from datetime import timedelta
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from scara_pin import URDF_PATH, load_robot
from scara_pin.core.exceptions import ScaraPinError
from scara_pin.sim.result import SimulationResult
from scara_pin.sweep.rollout import empty_outputs
from scara_pin.sweep.runner import SweepSpec, load_spec, read_store
from scara_pin.sweep.store import SweepStore

TRIED: Counter[str] = Counter()
"""Inputs tried per property (printed by the session summary in conftest.py)."""

FUZZ = settings(
    derandomize=True,
    database=None,
    deadline=timedelta(seconds=10),
    max_examples=150,
    suppress_health_check=[HealthCheck.too_slow],
)

SHIPPED = URDF_PATH.read_text()
ATTRIBUTES = [m.span(1) for m in re.finditer(r'="([^"]*)"', SHIPPED)]
ELEMENTS = [
    m.span() for m in re.finditer(r"<(inertial|mass|inertia|origin|axis|limit|joint|link)\b[^>]*/?>", SHIPPED)
]

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "0", "-0.0", " 3.0 ", "3.0 1.0", ""]),
    st.integers(-(10**30), 10**30).map(str),
    st.text(max_size=12),
)


def _contract(call: Callable[[], Any]) -> Any:
    """Run ``call``: return its value, or None if it raised a ScaraPinError; anything else fails."""
    try:
        return call()
    except ScaraPinError as e:
        message = str(e)
    assert message, "a typed error must say what was wrong"
    return None


@st.composite
def urdf_texts(draw: st.DrawFn) -> str:
    text = SHIPPED
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["attribute", "delete", "duplicate", "truncate", "insert"]))
        if kind == "attribute":
            lo, hi = draw(st.sampled_from(ATTRIBUTES))
            text = SHIPPED[:lo] + draw(NUMBERS).replace('"', "&quot;") + SHIPPED[hi:]
        elif kind == "delete":
            lo, hi = draw(st.sampled_from(ELEMENTS))
            text = SHIPPED[:lo] + SHIPPED[hi:]
        elif kind == "duplicate":
            lo, hi = draw(st.sampled_from(ELEMENTS))
            text = SHIPPED[:hi] + SHIPPED[lo:hi] + SHIPPED[hi:]
        elif kind == "truncate":
            text = text[: draw(st.integers(0, len(text)))]
        else:
            at = draw(st.integers(0, len(text)))
            text = text[:at] + draw(st.text(max_size=20)) + text[at:]
    return text


@FUZZ
@given(text=urdf_texts())
def test_mutated_urdf(tmp_path_factory: pytest.TempPathFactory, text: str) -> None:
    TRIED["URDF"] += 1
    path = tmp_path_factory.mktemp("urdf") / "arm.urdf"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    robot = _contract(lambda: load_robot(path))
    if robot is not None:  # a valid robot: finite, positive definite dynamics
        q = 0.5 * (np.asarray(robot.params.position_lower) + np.asarray(robot.params.position_upper))
        M = robot.mass_matrix(q)
        assert np.all(np.isfinite(M)) and np.linalg.eigvalsh(M)[0] > 0
        assert np.all(np.isfinite(robot.gravity(q)))


def _saved_result(directory: Path) -> Path:
    t = np.linspace(0.0, 0.05, 51)
    q = np.column_stack([np.sin(t), np.cos(t), 0.1 * t])
    return SimulationResult(t, q, q, q, q, q, q, metadata={"scenario": "fuzz", "dt": 0.001}).save(
        directory / "run.npz"
    )


@st.composite
def byte_mutations(draw: st.DrawFn, size: int) -> list[tuple[str, int, int]]:
    """Up to 4 edits of a byte string of length ``size``: (kind, position, value)."""
    return draw(
        st.lists(
            st.tuples(
                st.sampled_from(["flip", "truncate", "insert", "zero"]),
                st.integers(0, max(size - 1, 0)),
                st.integers(0, 255),
            ),
            min_size=1,
            max_size=4,
        )
    )


def _mutate(data: bytes, edits: list[tuple[str, int, int]]) -> bytes:
    buf = bytearray(data)
    for kind, at, value in edits:
        at = min(at, len(buf))
        if kind == "flip" and at < len(buf):
            buf[at] ^= value or 1
        elif kind == "truncate":
            del buf[at:]
        elif kind == "insert":
            buf[at:at] = bytes([value]) * (1 + value % 7)
        elif kind == "zero":
            buf[at : at + 64] = bytes(len(buf[at : at + 64]))
    return bytes(buf)


RESULT_SIZE = 20_000  # an upper bound of the saved result's size, for the edit positions


@FUZZ
@given(edits=byte_mutations(RESULT_SIZE))
def test_mutated_result_file(
    tmp_path_factory: pytest.TempPathFactory, edits: list[tuple[str, int, int]]
) -> None:
    TRIED["result .npz"] += 1
    directory = tmp_path_factory.mktemp("result")
    original = _saved_result(directory)
    data = original.read_bytes()
    assert len(data) < RESULT_SIZE
    damaged = directory / "damaged.npz"
    damaged.write_bytes(_mutate(data, edits))
    loaded = _contract(lambda: SimulationResult.load(damaged))
    if loaded is not None:
        assert all(np.all(np.isfinite(getattr(loaded, k))) for k in ("t", "q", "v", "q_d", "v_d", "tau", "u"))
    assert SimulationResult.load(original).metadata["scenario"] == "fuzz"  # never a lost file


FINITE_OR_NOT = st.floats(allow_nan=True, allow_infinity=True, width=64)


@FUZZ
@given(
    q=hnp.arrays(np.float64, hnp.array_shapes(min_dims=1, max_dims=3, max_side=4), elements=FINITE_OR_NOT),
    meta=st.recursive(
        st.none() | st.booleans() | FINITE_OR_NOT | st.text(max_size=5),
        lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=3), inner, max_size=3),
        max_leaves=8,
    ),
)
def test_result_arrays_and_metadata(
    tmp_path_factory: pytest.TempPathFactory, q: np.ndarray, meta: object
) -> None:
    """Any arrays and metadata: a valid result that round-trips, or a typed error."""
    TRIED["result arrays"] += 1
    directory = tmp_path_factory.mktemp("arrays")
    t = np.arange(q.shape[0], dtype=np.float64) * 1e-3 if q.ndim >= 1 else q
    made = _contract(lambda: SimulationResult(t, q, q, q, q, q, q, metadata={"m": meta}))
    if made is not None:
        assert all(np.all(np.isfinite(getattr(made, k))) for k in ("t", "q"))
        assert SimulationResult.load(made.save(directory / "new.npz")) == made


SPEC = SweepSpec({"payload": [0.0, 0.5]}, duration=0.1, chunk_size=1)


@FUZZ
@given(edits=byte_mutations(4000), which=st.sampled_from(["chunk-000000.npz", "sweep.json"]))
def test_mutated_store(
    tmp_path_factory: pytest.TempPathFactory, edits: list[tuple[str, int, int]], which: str
) -> None:
    """A damaged chunk or manifest: a table or a typed error; reading deletes nothing."""
    TRIED["sweep store"] += 1
    store = tmp_path_factory.mktemp("store") / "s"
    with SweepStore.open(store, SPEC, SPEC.inputs()) as writer:
        out = empty_outputs(1)
        out["max_error"][:] = 0.5
        writer.write(0, out)
    f = store / which
    f.write_bytes(_mutate(f.read_bytes(), edits))
    (store / ".chunk-000001.npz.1.x.tmp").write_bytes(b"a writer's temporary file")
    files = sorted(p.name for p in store.iterdir())
    table = _contract(lambda: read_store(store))
    if table is not None:
        assert set(table["row"].tolist()) <= {0, 1}
    assert sorted(p.name for p in store.iterdir()) == files  # a reader never deletes


SPEC_VALUES = st.recursive(
    st.none().map(lambda _: "x")
    | st.booleans()
    | st.integers(-(10**12), 10**12)
    | FINITE_OR_NOT
    | st.sampled_from(["thesis", "circle", "default", "p2p", "uniform"]),
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(st.sampled_from(["uniform", "normal", "choice", "lo"]), inner, max_size=2)
    ),
    max_leaves=10,
)
SPEC_KEYS = st.sampled_from(
    ["payload", "m3", "mass_error", "coulomb_scale", "omega", "zeta1", "G1", "gains", "scenario", "nope"]
)


@FUZZ
@given(
    d=st.fixed_dictionaries(
        {},
        optional={
            "sweep": st.dictionaries(
                st.sampled_from(["scenario", "duration", "dt", "chunk_size", "bogus"]),
                SPEC_VALUES,
                max_size=4,
            ),
            "grid": st.dictionaries(SPEC_KEYS, SPEC_VALUES, max_size=3),
            "sample": st.dictionaries(
                st.sampled_from(["n", "seed", "payload", "m3", "scenario"]), SPEC_VALUES, max_size=4
            ),
            "gains": st.dictionaries(st.sampled_from(["tuned", "default"]), SPEC_VALUES, max_size=2),
        },
    )
)
def test_random_specs(d: dict[str, Any]) -> None:
    """Any spec layout: a valid spec (bounded rows, stable canonical form) or a typed error."""
    TRIED["sweep spec"] += 1
    spec = _contract(lambda: SweepSpec.from_dict(d))
    if spec is not None:
        again = SweepSpec.from_dict(json.loads(json.dumps(spec.to_dict())))
        assert again.spec_hash == spec.spec_hash and again.n_rows == spec.n_rows >= 1


EXAMPLE_SPEC = (Path(__file__).parents[1] / "examples" / "payload_sweep.toml").read_bytes()


@FUZZ
@given(edits=byte_mutations(len(EXAMPLE_SPEC)))
def test_mutated_spec_file(
    tmp_path_factory: pytest.TempPathFactory, edits: list[tuple[str, int, int]]
) -> None:
    TRIED["sweep spec file"] += 1
    path = tmp_path_factory.mktemp("spec") / "spec.toml"
    path.write_bytes(_mutate(EXAMPLE_SPEC, edits))
    spec = _contract(lambda: load_spec(path))
    assert spec is None or spec.n_rows >= 1


ROBOT = load_robot()


@FUZZ
@given(
    arrays=st.tuples(
        *[
            hnp.arrays(
                np.float64,
                st.sampled_from([(3,), (2, 3), (4,), (2, 2), (1, 1, 3)]),
                elements=st.floats(allow_nan=True, allow_infinity=True)
                | st.sampled_from([1e200, -1e200, 1e154, 1e-300]),
            )
            for _ in range(3)
        ]
    ),
    method=st.sampled_from(["inverse_dynamics", "forward_dynamics", "bias_forces", "mass_matrix", "gravity"]),
)
def test_dynamics_on_any_arrays(arrays: tuple[np.ndarray, np.ndarray, np.ndarray], method: str) -> None:
    """Any joint arrays: finite dynamics of the matching shape, or StateError; never NaN."""
    TRIED["joint arrays"] += 1
    n_args = {"inverse_dynamics": 3, "forward_dynamics": 3, "bias_forces": 2, "mass_matrix": 1, "gravity": 1}[
        method
    ]
    out = _contract(lambda: getattr(ROBOT, method)(*arrays[:n_args]))
    if out is not None:
        assert np.all(np.isfinite(out))
        assert out.shape[: arrays[0].ndim - 1] == arrays[0].shape[:-1]


@FUZZ
@given(
    value=st.one_of(
        st.none(), st.text(max_size=4), st.lists(st.floats(), max_size=4), st.integers(), st.booleans()
    )
)
def test_joint_arguments_of_any_type(value: object) -> None:
    TRIED["argument types"] += 1
    out = _contract(lambda: ROBOT.gravity(value))  # type: ignore[arg-type]
    assert out is None or np.all(np.isfinite(out))


def test_fuzz_inputs_were_tried() -> None:
    """Runs last in this module: every property that ran saw inputs (an empty strategy would pass)."""
    assert all(n >= 10 for n in TRIED.values()), TRIED
