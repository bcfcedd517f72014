"""Every figure of scara_pin.report.plotting rendered with Agg and checked for content.

Each test draws the figure (``savefig`` to memory), then checks the axes count, that every
axis label carries a unit in brackets, that the title cites the thesis figure or equations
it reproduces, and the data: curves equal the inputs over the right extents.
"""

from __future__ import annotations

import importlib.util
import itertools
import re
import subprocess
import sys
from dataclasses import replace
from io import BytesIO
from pathlib import Path
from typing import Any, cast

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection, QuadMesh
from matplotlib.colors import to_rgba
from matplotlib.container import StemContainer
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from numpy.typing import NDArray

from scara_pin import (
    MissingDependencyError,
    OutputPathError,
    ParameterError,
    ResultFileError,
    Robot,
    StateError,
)
from scara_pin.control.controllers import PID, FuzzyComputedTorque, FuzzyGains
from scara_pin.control.factory import CONTROLLERS
from scara_pin.fuzzy.tsk import TSKFis, thesis_fis
from scara_pin.report.plotting import (
    CONTROLLER_COLORS,
    controller_color,
    plot_comparison,
    plot_control_surface,
    plot_errata,
    plot_error_distribution,
    plot_memberships,
    plot_rule_firing,
    plot_tracking,
    save_figure,
)
from scara_pin.sim.batch import BatchResult
from scara_pin.sim.metrics import REFERENCE_ERRORS, BatchMetrics, tracking_metrics
from scara_pin.sim.result import SimulationResult
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.thesis import closed_form as cf

Array = NDArray[np.float64]
UNIT = re.compile(r"\[[^\]]+\]")
CITES = re.compile(r"[Tt]hesis (Fig\.|Table|eqs?\.|ch\. 4)")


@pytest.fixture(scope="module")
def fis() -> TSKFis:
    return thesis_fis()


def render(fig: Figure) -> Figure:
    """Draw ``fig`` with Agg (what a notebook or savefig does) and return it."""
    buf = BytesIO()
    fig.savefig(buf, format="png", dpi=40)
    assert buf.getvalue().startswith(b"\x89PNG")
    return fig


def all_axes(fig: Figure) -> list[Any]:
    """The figure's axes and their secondary (child) axes."""
    return [a for ax in fig.axes for a in (ax, *ax.child_axes)]


def labels(ax: Any) -> list[str]:
    out = [ax.get_xlabel(), ax.get_ylabel()]
    if hasattr(ax, "get_zlabel"):
        out.append(ax.get_zlabel())
    return [s for s in out if s]


def assert_si_and_cited(fig: Figure, n_axes: int) -> None:
    render(fig)
    assert len(fig.axes) == n_axes
    for ax in all_axes(fig):
        for text in labels(ax):
            assert UNIT.search(text), f"axis label without a unit: {text!r}"
    suptitle = fig.get_suptitle()
    assert CITES.search(suptitle), suptitle


def line_data(ax: Axes) -> list[tuple[Array, Array]]:
    return [(np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)) for ln in ax.get_lines()]


# --- tracking (Fig. 4.4-4.15) -----------------------------------------------------------------


def test_tracking_grid_is_the_thesis_figures(short_result: SimulationResult) -> None:
    fig = plot_tracking(short_result)
    assert_si_and_cited(fig, 15)
    assert "Fig. 4.4-4.15" in fig.get_suptitle()
    axes = np.array(fig.axes).reshape(5, 3)
    r = short_result
    e = r.q_d - r.q
    expected = [
        [r.q_d, r.q],
        [e],
        [np.where(np.abs(e) > 0, np.abs(e), np.nan)],  # |e| on a log axis, exact zeros left out
        [r.v_d, r.v],
        [r.v_d - r.v],
    ]
    figs = set()
    for row in range(5):
        for j in range(3):
            ax = axes[row, j]
            data = [(x, y) for x, y in line_data(ax) if x.size == r.t.size]
            assert len(data) == len(expected[row])
            for (x, y), want in zip(data, expected[row], strict=True):
                assert (x[0], x[-1]) == (r.t[0], r.t[-1])
                np.testing.assert_array_equal(y, want[:, j])
            unit = ("rad", "rad", "m")[j] + ("/s" if row > 2 else "")
            assert UNIT.search(ax.get_ylabel()).group(0) == f"[{unit}]"  # type: ignore[union-attr]
            assert ax.get_yscale() == ("log" if row == 2 else "linear")
            figs.add(int(re.search(r"Fig\. 4\.(\d+)", ax.get_title()).group(1)))  # type: ignore[union-attr]
    assert figs == set(range(4, 16))
    assert [ax.get_xlabel() for ax in axes[4]] == ["time [s]"] * 3
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["desired", "actual"]


def assert_log_error_row_shows_the_steady_error(fig: Figure, result: SimulationResult) -> None:
    """The |e| row is log scale, its range holds the steady max and the peak, and both are marked."""
    axes = np.array(fig.axes).reshape(5, 3)
    metrics = tracking_metrics(result)
    for j, ax in enumerate(axes[2]):
        steady = metrics.joints[j].steady_max_abs_position_error
        peak = metrics.joints[j].max_abs_position_error
        low, high = ax.get_ylim()
        assert ax.get_yscale() == "log" and "log" in ax.get_ylabel()
        assert 0 < low < steady < high and peak < high
        assert high / low < 1e16  # a legible range, not an automatic floor at the double epsilon
        flat = [float(np.asarray(ln.get_ydata())[0]) for ln in ax.get_lines() if len(ln.get_ydata()) == 2]
        assert steady in flat and REFERENCE_ERRORS["thesis TSK (ch. 4)"][0] in flat
        texts = [t.get_text() for t in ax.texts]
        unit = ("rad", "rad", "m")[j]
        assert f"max for t ≥ 1 s: {steady:.2e} {unit}" in texts
        assert any("0.012" in t and "unit not stated" in t for t in texts)


def test_tracking_log_row_makes_the_steady_error_legible(thesis_result: SimulationResult) -> None:
    fig = render(plot_tracking(thesis_result))
    assert_log_error_row_shows_the_steady_error(fig, thesis_result)


def test_tracking_title_cites_the_thesis_only_for_its_scenario(robot: Robot) -> None:
    from scara_pin.sim.trajectory import scenario

    circle = simulate(robot, PID(gravity_nominal=robot), scenario("circle"), 0.2)
    title = render(plot_tracking(circle)).get_suptitle()
    assert "pid" in title and "circle" in title and "layout of thesis Fig. 4.4-4.15" in title


# --- memberships (Fig. 3.13-3.15) -------------------------------------------------------------


def test_memberships_show_the_five_terms(fis: TSKFis) -> None:
    gains = FuzzyGains.from_bandwidth()
    fig = plot_memberships(fis, gains=gains, joint=2)
    assert_si_and_cited(fig, 3)
    assert [f"Fig. 3.{k}" in ax.get_title() for k, ax in zip((13, 14, 15), fig.axes, strict=True)] == [
        True
    ] * 3
    for k, ax in enumerate(fig.axes[:2]):
        var = fis.inputs[k]
        data = line_data(ax)
        assert [ln.get_label() for ln in ax.get_lines()] == list(var.term_names)
        for x, _ in data:
            assert (x[0], x[-1]) == var.universe
        np.testing.assert_allclose(sum(y for _, y in data), 1.0, atol=1e-12)  # a Ruspini partition
        (sec,) = ax.child_axes
        lo, hi = sec.get_xlim()
        g = (gains.error, gains.rate)[k][2]
        np.testing.assert_allclose((lo, hi), np.array(var.universe) / g, rtol=1e-12)
        assert sec.get_xlabel().endswith("[m]" if k == 0 else "[m/s]")  # joint 3 is prismatic
    stems = fig.axes[2].containers[0]
    assert isinstance(stems, StemContainer)
    np.testing.assert_array_equal(stems.markerline.get_xdata(), fis.output.constants)
    assert [t.get_text() for t in fig.axes[2].texts] == list(fis.output.term_names)


def test_memberships_reject_batched_gains(fis: TSKFis) -> None:
    batched = FuzzyGains(np.ones((2, 3)), np.ones((2, 3)), np.ones((2, 3)))
    with pytest.raises(ParameterError, match="one robot's gains"):
        plot_memberships(fis, gains=batched)


# --- control surface (gensurf) ----------------------------------------------------------------


def test_control_surface_spans_the_output_range(fis: TSKFis) -> None:
    fig = plot_control_surface(fis, 41, gains=FuzzyGains.from_bandwidth())
    assert_si_and_cited(fig, 3)  # 3-D surface, map, colour bar
    assert "Table 3.1" in fig.get_suptitle()
    ax3, ax, _ = fig.axes
    assert ax3.name == "3d"
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    U = np.asarray(mesh.get_array()).reshape(41, 41)
    np.testing.assert_array_equal(U, fis.control_surface(41)[2])
    constants = np.asarray(fis.output.constants)
    assert (U.min(), U.max()) == pytest.approx((constants.min(), constants.max()), abs=1e-15)
    assert ax3.get_xlim() == fis.inputs[0].universe and ax3.get_ylim() == fis.inputs[1].universe
    z_lo, z_hi = cast(Any, ax3).get_zlim()  # an mplot3d Axes3D (untyped)
    assert z_lo <= U.min() and z_hi >= U.max() and z_hi - z_lo < 1.2 * (U.max() - U.min())
    assert {c.get_xlabel() or c.get_ylabel() for c in ax.child_axes} == {
        "e of joint 1 [rad]",
        "ė of joint 1 [rad/s]",
    }


# --- rule viewer (Fig. 3.16, 4.3) -------------------------------------------------------------


@pytest.mark.parametrize(
    ("e", "de", "clipped"), [(30.0, -10.0, (30.0, -10.0)), (200.0, -300.0, (90.0, -90.0))]
)
def test_rule_firing_image_is_the_normalised_firing(
    fis: TSKFis, e: float, de: float, clipped: tuple[float, float]
) -> None:
    fig = plot_rule_firing(fis, e, de)
    assert_si_and_cited(fig, 5)  # two inputs, rule table, output, colour bar
    assert "Fig. 3.16" in fig.get_suptitle() and "Fig. 4.3" in fig.get_suptitle()
    a1, a2, ar, ao, _ = fig.axes
    (image,) = [im for im in ar.get_images() if isinstance(im, AxesImage)]
    w = np.asarray(image.get_array())
    np.testing.assert_array_equal(w, fis.rule_firing(*clipped))
    assert w.sum() == pytest.approx(1.0, abs=1e-15)
    assert len(ar.texts) == 25
    for ax, x in ((a1, clipped[0]), (a2, clipped[1])):
        marker = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        assert np.asarray(marker[0].get_xdata(), float)[0] == x
    bars = [p.get_height() for p in ao.patches if isinstance(p, Rectangle)]
    assert sum(bars) == pytest.approx(1.0, abs=1e-15)
    (u_line,) = [ln for ln in ao.get_lines() if isinstance(ln, Line2D)]
    assert np.asarray(u_line.get_xdata(), float)[0] == pytest.approx(float(fis.evaluate(*clipped)), abs=1e-16)


# --- errata (A.42, A.44, A.38) ----------------------------------------------------------------

# Panels (row, column) of plot_errata: rows D (A.42), D + J (A.44), h (A.38); columns 11, 12, 21
# for D and 1, 2, 3 for h. Where the printed form is wrong (ERRATA, checked by cross_check):
WRONG_GENERIC = {(0, 0), (0, 1), (1, 0), (1, 2), (2, 0), (2, 1)}
WRONG_THESIS = WRONG_GENERIC - {(1, 2)}  # A.44-D21 vanishes with l1 = l2


@pytest.mark.parametrize("which", ["generic", "thesis"])
def test_errata_curves_differ_exactly_where_an_erratum_says(
    which: str, robot: Robot, generic_robot: Robot
) -> None:
    arm, wrong = (generic_robot, WRONG_GENERIC) if which == "generic" else (robot, WRONG_THESIS)
    fig = plot_errata(arm, n=91)
    assert_si_and_cited(fig, 9)
    axes = np.array(fig.axes).reshape(3, 3)
    for (row, col), ax in np.ndenumerate(axes):
        (x, corrected), (_, printed), (xp, pin_values) = line_data(ax)
        assert (x[0], x[-1], x.size) == (-np.pi, np.pi, 91)
        gap = np.abs(printed - corrected).max()
        if (row, col) in wrong:
            assert gap > 1e-3, (row, col, gap)
            assert "erratum" in ax.get_title()
        else:
            assert gap < 1e-12, (row, col, gap)
        np.testing.assert_allclose(pin_values, np.interp(xp, x, corrected), atol=1e-12)  # Pinocchio agrees
        assert ax.get_ylabel().endswith("[N·m]" if row == 2 else "[kg·m²]")
    if which == "thesis":
        assert "hidden: l1 = l2" in axes[1, 2].get_title()
    # the (1, 1) curve of D + J is the closed form of eq. (A.44)
    (x, d11), *_ = line_data(axes[1, 0])
    q = np.column_stack([np.full_like(x, 0.4), x, np.full_like(x, 0.05)])
    np.testing.assert_allclose(d11, cf.mass_matrix(q, arm.params)[:, 0, 0], rtol=1e-14)


def test_errata_rejects_bad_sweeps(generic_robot: Robot) -> None:
    with pytest.raises(StateError, match="one value per joint"):
        plot_errata(generic_robot, v=[0.8, -0.6])
    with pytest.raises(ParameterError, match="n >= 2"):
        plot_errata(generic_robot, n=1)


# --- comparison and distributions (ch. 4, 0.012) ----------------------------------------------


@pytest.fixture(scope="module")
def two_runs(robot: Robot) -> dict[str, SimulationResult]:
    traj = ThesisTrajectory()
    return {
        "pid": simulate(robot, PID(gravity_nominal=robot), traj, 1.2),
        "pid, soft": simulate(robot, PID(kp=900.0, ki=0.0, kd=60.0, gravity_nominal=robot), traj, 1.2),
    }


def scatter_points(ax: Axes) -> tuple[Array, list[tuple[float, ...]]]:
    """Values and face colours of the points drawn on ``ax``."""
    pts = [c for c in ax.collections if isinstance(c, PathCollection) and np.size(c.get_offsets())]
    assert len(pts) == 1
    return np.asarray(pts[0].get_offsets())[:, 1], [tuple(c) for c in np.asarray(pts[0].get_facecolor())]


def test_comparison_points_are_the_metrics(two_runs: dict[str, SimulationResult]) -> None:
    fig = plot_comparison(two_runs)
    assert_si_and_cited(fig, 9)
    axes = np.array(fig.axes).reshape(3, 3)
    metrics = [tracking_metrics(r) for r in two_runs.values()]
    attrs = ("max_abs_position_error", "steady_max_abs_position_error", "rms_position_error")
    pid = to_rgba(controller_color("pid"))
    for j in range(3):
        for row, attr in enumerate(attrs):
            ax = axes[row, j]
            want = [getattr(m.joints[j], attr) for m in metrics]
            values, colors = scatter_points(ax)
            np.testing.assert_array_equal(values, want)
            assert colors == [pid, pid]  # colour = controller, not position
            assert [t.get_text() for t in ax.texts] == [f"{v:.2g}" for v in want]  # every value annotated
            low, high = ax.get_ylim()
            assert ax.get_yscale() == "log" and ax.get_ylabel().endswith("log scale")
            assert low < min(want) and max(want) < high and high / low < 1e3 * max(want) / min(want)
            assert not any(isinstance(p, Rectangle) and p.get_height() > 0 for p in ax.patches)  # no bars
        refs = sorted(float(np.asarray(ln.get_ydata())[0]) for ln in axes[0, j].get_lines())
        assert refs == sorted(pos for pos, _ in REFERENCE_ERRORS.values())
        assert axes[0, j].get_ylabel() == f"max |e| [{('rad', 'rad', 'm')[j]}], log scale"
    assert [t.get_text() for t in axes[2, 0].get_xticklabels()] == list(two_runs)
    title = fig.get_suptitle()
    assert "pid" in title and "thesis scenario" in title and "Fig. 4.5, 4.7, 4.9" in title
    assert "unit not stated" in title
    by_metadata = plot_comparison(list(two_runs.values()))
    assert [t.get_text() for t in by_metadata.axes[6].get_xticklabels()] == ["pid\nthesis"] * 2
    with pytest.raises(ParameterError):
        plot_comparison([])


def test_comparison_shows_exact_zeros_and_names_other_scenarios(robot: Robot) -> None:
    from scara_pin.sim.trajectory import scenario

    run = simulate(robot, PID(gravity_nominal=robot), scenario("circle"), 1.2)
    q = run.q.copy()
    q[:, 0] = run.q_d[:, 0]  # joint 1 follows exactly: its errors are 0
    exact = replace(run, q=q)
    fig = render(plot_comparison({"pid": run, "pid, exact joint 3": exact}))
    ax = np.array(fig.axes).reshape(3, 3)[0, 0]
    values, _ = scatter_points(ax)
    np.testing.assert_array_equal(values, [tracking_metrics(run).joints[0].max_abs_position_error])
    zeros = [ln for ln in ax.get_lines() if ln.get_marker() == "v"]
    assert len(zeros) == 1 and list(zeros[0].get_xdata()) == [1]  # drawn at its run, on the bottom edge
    assert "0 (exact)" in [t.get_text() for t in ax.texts]
    title = fig.get_suptitle()
    assert "circle scenario" in title and "Fig. 4.5" not in title and "thesis ch. 4" in title


def test_comparison_tick_labels_do_not_overlap(two_runs: dict[str, SimulationResult]) -> None:
    run = two_runs["pid"]
    long = {f"{name}, payload {p:g} kg, masses +20 %": run for name in ("pid", "fuzzy-pd") for p in (0.5, 1)}
    fig = plot_comparison(long)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()  # type: ignore[no-untyped-call]
    renderer = canvas.get_renderer()  # type: ignore[no-untyped-call]
    for ax in fig.axes[6:]:
        boxes = [t.get_window_extent(renderer) for t in ax.get_xticklabels()]
        assert len(boxes) == 4
        for a, b in itertools.pairwise(boxes):
            assert not a.overlaps(b), (a, b)


def fake_batch(values: Array, diverged: NDArray[np.bool_]) -> BatchResult:
    """A metrics-only BatchResult with ``values`` (B, 3) as every metric; diverged rows are inf."""
    v = np.where(diverged[:, None], np.inf, values)
    steady = np.full(len(v), 9001)
    metrics = BatchMetrics(v, v, v, v, v, v, diverged.astype(bool), steady)  # bool flags, as simulate_batch's
    return BatchResult(
        np.arange(0.0), None, None, None, None, None, None, metrics, ("joint1", "joint2", "joint3")
    )


def test_error_distribution_boxes_are_the_batch_metrics() -> None:
    rng = np.random.default_rng(5)
    a = 10.0 ** rng.uniform(-4, -2, (12, 3))
    b = 10.0 ** rng.uniform(-3, -1, (12, 3))
    b[4, 0] = 0.0  # an exact zero: left out of a log axis, counted in the tick
    dead = np.zeros(12, dtype=bool)
    dead[[2, 7]] = True
    batches = {"fuzzy-ct": fake_batch(a, np.zeros(12, dtype=bool)), "pid": fake_batch(b, dead)}
    fig = plot_error_distribution(batches)
    assert_si_and_cited(fig, 3)
    for j, ax in enumerate(fig.axes):
        dots = [ln for ln in ax.get_lines() if ln.get_marker() == "."]
        np.testing.assert_array_equal(np.asarray(dots[0].get_ydata(), float), a[:, j])
        keep = ~dead & (b[:, j] > 0)
        np.testing.assert_array_equal(np.asarray(dots[1].get_ydata(), float), b[keep, j])
        assert [to_rgba(d.get_color()) for d in dots] == [to_rgba(controller_color(k)) for k in batches]
        medians = sorted(float(y[0]) for x, y in line_data(ax) if x.size == 2 and y[0] == y[1])
        for want in (np.median(a[:, j]), np.median(b[keep, j])):
            assert min(abs(m - want) for m in medians) < 1e-15
        assert ax.get_yscale() == "log"
        assert ax.get_ylabel().endswith(f"[{('rad', 'rad', 'm')[j]}], log scale")
    ticks = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert ticks == ["fuzzy-ct", "pid\n2 of 12 diverged"]
    zero_marks = [[ln for ln in ax.get_lines() if ln.get_marker() == "v"] for ax in fig.axes]
    assert [len(z) for z in zero_marks] == [1, 0, 0] and np.asarray(
        zero_marks[0][0].get_xdata()
    ).tolist() == [1]
    assert [t.get_text() for t in fig.axes[0].texts] == ["1 × 0 (exact)"]
    assert "fuzzy-ct, pid" in fig.get_suptitle()
    with pytest.raises(ParameterError):
        plot_error_distribution({"A": fake_batch(a, dead)}, metric="max_abs_torque")  # type: ignore[arg-type]


def test_one_colour_per_controller_across_figures() -> None:
    assert len(set(CONTROLLER_COLORS.values())) == len(CONTROLLER_COLORS)
    assert set(CONTROLLER_COLORS) >= set(CONTROLLERS)
    assert controller_color("my-law") == controller_color("my-law")  # stable for others too
    assert controller_color("my-law") not in CONTROLLER_COLORS.values()


# --- files and the optional dependency --------------------------------------------------------


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_save_figure_writes_the_format_of_the_suffix(fis: TSKFis, tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"mf{suffix}"
    save_figure(plot_memberships(fis), path, dpi=50)
    head = path.read_bytes()[:200]
    assert head.startswith(b"\x89PNG") if suffix == ".png" else b"<svg" in head or b"<?xml" in head
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left


def test_matplotlib_is_imported_only_when_drawing() -> None:
    code = "import sys, scara_pin.report.plotting; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_missing_matplotlib_says_how_to_install(fis: TSKFis, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)  # import raises ImportError
    with pytest.raises(MissingDependencyError, match=re.escape("pip install 'scara-pin[plot]'")):
        plot_memberships(fis)


def _png_size(data: bytes) -> tuple[int, int]:
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


CURVE_RADIUS = 2
"""Pixels a curve may move between matplotlib releases (antialiasing): 3.10 vs 3.11 need 2."""
CURVE_UNMATCHED = 0.02
"""Largest share of curve pixels with no curve pixel of the other image within CURVE_RADIUS.

Measured: matplotlib 3.10 vs 3.11 on the README figure 0.6 %; a 9 s run drawn instead of the
10 s one 27 %.
"""


def _curve_pixels(png: bytes) -> NDArray[np.bool_]:
    """Mask of the coloured pixels (the plotted curves; text, axes and grid are grey)."""
    from PIL import Image

    rgb = np.asarray(Image.open(BytesIO(png)).convert("RGB"), dtype=np.int16)
    return np.asarray(rgb.max(axis=2) - rgb.min(axis=2) > 60)


def _unmatched(a: NDArray[np.bool_], b: NDArray[np.bool_]) -> float:
    """Share of ``a``'s pixels farther than CURVE_RADIUS (Chebyshev) from every pixel of ``b``."""
    r = CURVE_RADIUS
    padded = np.pad(b, r)
    near = np.zeros_like(b)
    for dy in range(2 * r + 1):
        for dx in range(2 * r + 1):
            near |= padded[dy : dy + b.shape[0], dx : dx + b.shape[1]]
    return float((a & ~near).sum() / max(int(a.sum()), 1))


def _same_curves(png: bytes, other: bytes) -> bool:
    a, b = _curve_pixels(png), _curve_pixels(other)
    if a.shape != b.shape or a.sum() < 1000:
        return False
    return max(_unmatched(a, b), _unmatched(b, a)) <= CURVE_UNMATCHED


def test_readme_figure_is_generated_by_the_script(tmp_path: Path) -> None:
    """docs/thesis_tracking.png (embedded in README) shows what scripts/make_readme_figure.py draws.

    Compared by content, not bytes: matplotlib releases encode and antialias the same figure
    differently (3.10: 105 548 bytes, 3.11: 128 809), so the curves must coincide to 2 px.
    """
    repo = Path(__file__).resolve().parents[1]
    committed = (repo / "docs" / "thesis_tracking.png").read_bytes()
    assert len(committed) < 300_000
    out = tmp_path / "fig.png"
    script = repo / "scripts" / "make_readme_figure.py"
    subprocess.run([sys.executable, str(script), str(out)], check=True, capture_output=True)
    assert _png_size(out.read_bytes()) == _png_size(committed) == (1040, 960)
    assert _same_curves(out.read_bytes(), committed)


def test_readme_figure_shows_the_steady_state_error_on_a_log_axis() -> None:
    """The README figure's |e| row: log scale, a range holding the t ≥ 1 s maximum it marks."""
    path = Path(__file__).resolve().parents[1] / "scripts" / "make_readme_figure.py"
    spec = importlib.util.spec_from_file_location("make_readme_figure", path)
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    result, fig = script.figure()
    render(fig)
    assert_log_error_row_shows_the_steady_error(fig, result)


def test_the_figure_comparison_tells_another_run_apart(robot: Robot) -> None:
    """A 9 s run drawn the same way is not the README figure (its curves are squeezed)."""
    committed = (Path(__file__).resolve().parents[1] / "docs" / "thesis_tracking.png").read_bytes()
    shorter = simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 9.0)
    buffer = BytesIO()
    plot_tracking(shorter).savefig(buffer, format="png", dpi=80)
    assert _png_size(buffer.getvalue()) == (1040, 960)
    assert not _same_curves(buffer.getvalue(), committed)
    assert _same_curves(committed, committed)


@pytest.mark.parametrize(
    ("name", "dpi", "error", "message"),
    [
        (
            "mf.xyz",
            50,
            OutputPathError,
            r"a figure is a \.png/.*\.pdf/.* file, not '\.xyz'; name it e.g. 'mf\.png'",
        ),
        ("mf.png", "high", ParameterError, "dpi must be a finite number > 0, got 'high'"),
        ("mf.png", np.nan, ParameterError, "dpi must be a finite number > 0, got nan"),
        (
            "mf.png",
            10**4,
            ParameterError,
            r"dpi 10000: a 130000 × 38000 pixel image exceeds 134217728 pixels",
        ),
    ],
)
def test_save_figure_refuses_before_drawing(
    fis: TSKFis, tmp_path: Path, name: str, dpi: Any, error: type[Exception], message: str
) -> None:
    """v0.1: matplotlib's ValueError (unknown format), TypeError (dpi "high") or a 5 GB canvas."""
    with pytest.raises(error, match=message):
        save_figure(plot_memberships(fis), tmp_path / name, dpi=dpi)
    assert list(tmp_path.iterdir()) == []


def test_save_figure_refuses_what_is_not_a_figure_or_a_path(fis: TSKFis, tmp_path: Path) -> None:
    """v0.1: AttributeError ('str' object has no attribute 'savefig'), TypeError for a None path."""
    with pytest.raises(ParameterError, match=r"fig must be a matplotlib Figure \(e\.g\. plot_tracking"):
        save_figure("figure", tmp_path / "mf.png")  # type: ignore[arg-type]
    with pytest.raises(OutputPathError, match="an output path must be a str or path-like, got NoneType"):
        save_figure(plot_memberships(fis), None)  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


def test_figures_of_runs_refuse_what_is_not_a_run(short_result: SimulationResult) -> None:
    """v0.1: AttributeError ('str' object has no attribute 't' / 'metadata' / 'items')."""
    with pytest.raises(ParameterError, match=r"plot_tracking needs SimulationResults .*got str"):
        plot_tracking("run.npz")  # type: ignore[arg-type]
    with pytest.raises(
        ParameterError, match="results must be a mapping label -> SimulationResult or a sequence"
    ):
        plot_comparison("run.npz")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"plot_comparison needs SimulationResults .*got int"):
        plot_comparison({"a": short_result, "b": 3})  # type: ignore[dict-item]
    with pytest.raises(ParameterError, match="need a mapping label -> BatchResult"):
        plot_error_distribution([fake_batch(np.ones((2, 3)), np.zeros(2, dtype=bool))])  # type: ignore[arg-type]
    with pytest.raises(
        ParameterError, match="batches must map labels to BatchResults, got a SimulationResult"
    ):
        plot_error_distribution({"a": short_result})  # type: ignore[dict-item]


def _run_of(names: tuple[str, ...]) -> SimulationResult:
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 0.1, 20)
    q = rng.normal(scale=0.01, size=(20, len(names)))
    return SimulationResult(t, q, q, q, q, q, q, joint_names=names)


def test_figures_refuse_runs_of_another_arm() -> None:
    """v0.1: a Panda run drew 3 of its joints as the thesis arm's (joint 3 in [m]); 2 joints: IndexError."""
    panda = tuple(f"panda_joint{i}" for i in range(1, 8))
    with pytest.raises(
        ParameterError, match=r"plot_tracking draws the 3 joints of the thesis arm; this run has 7"
    ):
        plot_tracking(_run_of(panda))
    with pytest.raises(
        ParameterError, match=r"plot_comparison draws the 3 joints .*this run has 2 \(\['a', 'b'\]\)"
    ):
        plot_comparison([_run_of(("a", "b"))])
    with pytest.raises(
        ResultFileError, match=r"the run is from a robot with joints \['a', 'b', 'c'\], not \['joint1'"
    ):
        plot_tracking(_run_of(("a", "b", "c")))
    odd = fake_batch(np.ones((2, 3)), np.zeros(2, dtype=bool))
    odd = replace(odd, joint_names=("a", "b", "c"))
    with pytest.raises(ResultFileError, match="plot_error_distribution: the run is from a robot with joints"):
        plot_error_distribution({"pid": odd})
