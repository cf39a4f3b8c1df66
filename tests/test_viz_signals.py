"""segdmp.viz.plot_signals: the nine CNN signals over time, phases shaded, events marked."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from segdmp.data import Demonstration, DemonstrationError, Phase  # noqa: E402
from segdmp.viz import PHASE_COLOURS, plot_signals  # noqa: E402


def _demo(n=250):
    t = np.arange(n) / 125.0
    rng = np.random.default_rng(0)
    gripper = np.zeros(n, dtype=np.int8)
    gripper[50:200] = 1
    phase = np.repeat([1, 2, 3, 4, 5], n // 5).astype(np.int8)
    return Demonstration(
        t_s=t + 3.0,
        position_m=np.zeros((n, 3)),
        quaternion_wxyz=np.tile([1.0, 0, 0, 0], (n, 1)),
        linear_velocity_mps=rng.normal(size=(n, 3)) * 0.1,
        force_N=rng.normal(size=(n, 3)),
        torque_Nm=rng.normal(size=(n, 3)) * 0.01,
        gripper_command=gripper,
        phase=phase,
    )


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_three_axes_with_the_signals_in_order():
    demo = _demo()
    axes = plot_signals(demo)
    assert len(axes) == 3
    signals = (demo.force_N, demo.torque_Nm, demo.linear_velocity_mps)
    for ax, values in zip(axes, signals, strict=True):
        data = [line for line in ax.get_lines() if len(line.get_xdata()) == demo.n_samples]
        assert len(data) == 3
        np.testing.assert_allclose(data[0].get_xdata(), demo.t_s - 3.0)  # time from the start
        for column, line in enumerate(data):
            np.testing.assert_allclose(line.get_ydata(), values[:, column])
    assert axes[0].get_ylabel() == "force [N]" and axes[2].get_xlabel() == "time [s]"


def test_phases_shaded_and_events_marked_once_in_the_legend():
    demo = _demo()
    axes = plot_signals(demo, markers={"contact onset": 120})
    # five phase runs shaded on every axes
    assert all(len(ax.patches) == 5 for ax in axes)
    np.testing.assert_allclose(
        axes[1].patches[3].get_facecolor()[:3], PHASE_COLOURS[Phase.INSERTION]
    )
    legend_texts = [text.get_text() for text in axes[0].get_legend().get_texts()]
    assert legend_texts[:5] == [
        "initial approach",
        "pickup",
        "insertion approach",
        "insertion",
        "retraction",
    ]
    assert legend_texts[5:] == ["grasp", "release", "contact onset"]
    vertical = [line for line in axes[2].get_lines() if len(line.get_xdata()) == 2]
    assert sorted(round(float(line.get_xdata()[0]), 3) for line in vertical) == [0.4, 0.96, 1.6]


def test_window_and_options():
    demo = _demo()
    axes = plot_signals(demo, time_range_s=(0.5, 1.0), shade_phases=False, mark_gripper=False)
    assert axes[2].get_xlim() == (0.5, 1.0)
    assert all(len(ax.patches) == 0 for ax in axes)
    fig, own = plt.subplots(3, 1)
    assert plot_signals(demo, axes=own)[0] is own[0]


def test_bad_input_is_named():
    demo = _demo()
    with pytest.raises(DemonstrationError, match="force_N"):
        plot_signals(Demonstration(demo.t_s, demo.position_m, demo.quaternion_wxyz))
    with pytest.raises(ValueError, match="time_range_s"):
        plot_signals(demo, time_range_s=(2.0, 1.0))
    with pytest.raises(ValueError, match="marker 'x'"):
        plot_signals(demo, markers={"x": 10_000})
    fig, two = plt.subplots(2, 1)
    with pytest.raises(ValueError, match="3 matplotlib axes"):
        plot_signals(demo, axes=two)
