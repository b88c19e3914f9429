"""The paper's figures by content, as matplotlib's own tests do: titles, lines, limits, legends.

Built from short runs of both cases; nothing is saved. Checked: one colon at most in a title,
the plotted data are the runs' arrays, legends stand outside every axes, the 3D tip plots use
one cube for x, y and z, and the payload sweep draws only results.
"""

from __future__ import annotations

import numpy as np
import pytest
from _figure_checks import texts_outside
from matplotlib.backends.backend_agg import FigureCanvasAgg
from mpl_toolkits.mplot3d import proj3d

import ndo_pin.sim as sim
from ndo_pin.reproduction import run_case
from ndo_pin.sim.figures import case_figures, sweep_figure


@pytest.fixture(scope="module")
def cases():
    return {s.name: run_case(s, duration=1.5) for s in (sim.RIPPLE, sim.FRICTION_PAYLOAD)}


@pytest.fixture(scope="module")
def figures(cases):
    made = {}
    for name, case in cases.items():
        for kind, fig in case_figures(case.scenario.title, case.without, case.with_ndo).items():
            FigureCanvasAgg(fig).draw()  # lay out, so that extents are final
            made[name, kind] = fig
    return made


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_titles_name_the_figure_then_the_case_with_one_colon(figures, cases):
    for (name, _kind), fig in figures.items():
        title = fig.get_suptitle().replace("\u00a0", " ")  # no-break spaces before units
        assert title.endswith(f" — {cases[name].scenario.title}"), title
        assert title.count(":") <= 1, title


def _screen_points(ax, line) -> np.ndarray:
    """A line's data in display pixels (3D lines through the axes' projection)."""
    if hasattr(line, "get_data_3d"):
        x, y, _ = proj3d.proj_transform(*line.get_data_3d(), ax.get_proj())
    else:
        x, y = line.get_data()
    return ax.transData.transform(np.column_stack([x, y]))


def test_legends_stand_outside_the_data(figures):
    for key, fig in figures.items():
        assert all(ax.get_legend() is None for ax in fig.axes), key
        (legend,) = fig.legends
        box = legend.get_window_extent()
        assert not _overlaps(box, fig._suptitle.get_window_extent()), key
        for ax in fig.axes:
            if ax.name != "3d":  # a 3D axes' box is its whole panel, margins included
                assert not _overlaps(box, ax.get_window_extent()), (key, ax.get_title())
            for line in ax.get_lines():
                points = _screen_points(ax, line)
                inside = (
                    (points[:, 0] > box.x0) & (points[:, 0] < box.x1)
                    & (points[:, 1] > box.y0) & (points[:, 1] < box.y1)
                )  # fmt: skip
                assert not inside.any(), (key, line.get_label())


def test_joint_panels_plot_the_runs(figures, cases):
    case = cases["ripple"]
    disturbance = figures["ripple", "disturbance"]
    assert len(disturbance.axes) == 3
    for j, ax in enumerate(disturbance.axes):
        actual, estimated = ax.get_lines()
        np.testing.assert_array_equal(actual.get_xdata(), case.with_ndo.time)
        np.testing.assert_array_equal(actual.get_ydata(), case.with_ndo.f_dis[:, j])
        np.testing.assert_array_equal(estimated.get_ydata(), case.with_ndo.f_hat[:, j])
        assert ax.get_ylabel() == f"joint {j + 1} [N·m]"
    control = figures["ripple", "control_input"]
    for j, ax in enumerate(control.axes):
        without, with_ndo = ax.get_lines()
        np.testing.assert_array_equal(without.get_ydata(), case.without.tau[:, j])
        np.testing.assert_array_equal(with_ndo.get_ydata(), case.with_ndo.tau[:, j])
    angles = figures["ripple", "joint_angles"]
    assert [ax.get_title() for ax in angles.axes[:2]] == ["without NDO", "with NDO"]
    assert angles.axes[0].get_xlim()[1] == pytest.approx(1.5, rel=0.1)  # honours the duration


def test_tip_paths_share_one_cube(figures, cases):
    for name in cases:
        fig = figures[name, "tip_trajectory"]
        assert len(fig.axes) == 2
        limits = np.array([[ax.get_xlim(), ax.get_ylim(), ax.get_zlim()] for ax in fig.axes])
        np.testing.assert_allclose(limits[0], limits[1], rtol=0, atol=0)
        spans = limits[0, :, 1] - limits[0, :, 0]
        np.testing.assert_allclose(spans, spans[0], rtol=1e-12)  # equal scale on x, y, z
        for ax in fig.axes:
            np.testing.assert_allclose(ax.get_box_aspect(), ax.get_box_aspect()[0], rtol=1e-12)
            for line in ax.get_lines():
                x, y, z = line.get_data_3d()
                for values, (low, high) in zip((x, y, z), limits[0], strict=True):
                    assert low <= values.min() and values.max() <= high


def test_sweep_draws_only_results(cases):
    case = cases["friction_payload"]
    from ndo_pin.sim.sweep import SweepRow

    rows = [SweepRow(m, case.metrics_without, case.metrics_with) for m in (0.0, 2.0)]
    fig = sweep_figure(rows)
    rmse, ratio = fig.axes
    assert len(rmse.get_lines()) == 2 and len(ratio.get_lines()) == 1  # no "target" line
    np.testing.assert_allclose(ratio.get_lines()[0].get_ydata(), [r.improvement for r in rows])
    assert ratio.get_legend() is None and "target" not in " ".join(
        t.get_text() for ax in fig.axes for t in ax.texts
    )
    assert fig.get_suptitle().count(":") == 0
    FigureCanvasAgg(fig).draw()
    box = rmse.get_legend().get_window_extent()
    for line in rmse.get_lines():
        x, y = _screen_points(rmse, line).T
        assert not ((x > box.x0) & (x < box.x1) & (y > box.y0) & (y < box.y1)).any()


def test_no_text_is_cut_at_the_figure_edge(figures):
    for key, fig in figures.items():
        assert texts_outside(fig) == [], key  # case 2's long titles wrap instead


def test_a_wrapped_title_keeps_each_number_with_its_unit(figures):
    fig = figures["friction_payload", "disturbance"]
    lines = fig._suptitle._get_wrapped_text().splitlines()
    assert len(lines) == 2, lines  # it does wrap (one column of panels)
    assert "2\u00a0kg" in fig.get_suptitle()
    assert not any(line.rstrip().endswith(("2", "2\u00a0")) for line in lines[:-1]), lines


def test_3d_tick_and_axis_labels_do_not_run_into_each_other(figures):
    for name in ("ripple", "friction_payload"):
        fig = figures[name, "tip_trajectory"]
        renderer = fig.canvas.get_renderer()
        for ax in fig.axes:
            boxes = [  # the drawn ones: matplotlib keeps labels of ticks beyond the limits
                tick.label1.get_window_extent(renderer)
                for axis in (ax.xaxis, ax.yaxis, ax.zaxis)
                for tick in axis.get_major_ticks()
                if min(axis.get_view_interval()) <= tick.get_loc() <= max(axis.get_view_interval())
                and tick.label1.get_text()
            ]
            assert len(boxes) >= 9  # three or more ticks on each axis
            boxes += [axis.label.get_window_extent(renderer) for axis in (ax.xaxis, ax.yaxis)]
            for i, a in enumerate(boxes):
                for b in boxes[i + 1 :]:
                    assert not _overlaps(a, b), (name, a, b)


def test_a_seven_joint_run_gets_a_row_of_panels_per_joint():
    from ndo_pin.sim.scenarios import Scenario
    from ndo_pin.sim.simulate import simulate

    run = simulate(Scenario(robot="panda_arm", duration=0.05), compensate=False)
    figures = case_figures("Panda", run, run)
    counts = {kind: len(fig.axes) for kind, fig in figures.items()}
    assert counts == {
        "disturbance": 7,
        "joint_angles": 14,
        "control_input": 7,
        "tip_trajectory": 2,
        "tracking_error": 7,
    }
    last = figures["disturbance"].axes[6]
    np.testing.assert_array_equal(last.get_lines()[0].get_ydata(), run.f_dis[:, 6])
    angles = figures["joint_angles"].axes
    np.testing.assert_array_equal(angles[13].get_lines()[1].get_ydata(), run.q[:, 6])
