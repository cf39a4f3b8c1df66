"""segdmp.viz.plot_path_3d: 3-D TCP paths coloured by phase."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from segdmp.data import Phase  # noqa: E402
from segdmp.viz import PHASE_COLOURS, plot_path_3d  # noqa: E402


@pytest.fixture
def ax():
    fig = plt.figure()
    yield fig.add_subplot(projection="3d")
    plt.close(fig)


def _path(n=200):
    s = np.linspace(0, 1, n)
    return np.column_stack([0.4 + 0.1 * s, 0.2 * np.sin(3 * s), 0.3 - 0.2 * s])


def test_phases_get_their_colours_and_one_legend_entry_each(ax):
    phase = np.repeat([1, 3, 4, 3], 50).astype(np.int8)
    artists = plot_path_3d(ax, _path(), phase=phase)
    lines = ax.get_lines()
    assert len(lines) == 4  # one per run of equal phase
    labels = [line.get_label() for line in lines if not line.get_label().startswith("_")]
    assert labels == ["initial approach", "insertion approach", "insertion"]
    np.testing.assert_allclose(lines[2].get_color(), PHASE_COLOURS[Phase.INSERTION])
    # consecutive runs share their boundary sample, so the drawn path has no gaps
    first_end = np.array(lines[0].get_data_3d())[:, -1]
    second_start = np.array(lines[1].get_data_3d())[:, 0]
    np.testing.assert_allclose(first_end, second_start)
    assert len(artists) == 6  # 4 lines + start and end markers
    assert ax.get_xlabel() == "x [m]" and ax.get_zlabel() == "z [m]"


def test_single_colour_path(ax):
    artists = plot_path_3d(ax, _path(), label="demo 1", color="C2", mark_ends=False)
    assert len(artists) == 1 and artists[0].get_label() == "demo 1"


def test_bad_paths_are_refused(ax):
    with pytest.raises(ValueError, match=r"shape \(N >= 2, 3\)"):
        plot_path_3d(ax, np.zeros((5, 2)))
    bad = _path()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        plot_path_3d(ax, bad)
    with pytest.raises(ValueError, match="phase must have shape"):
        plot_path_3d(ax, _path(), phase=np.zeros(10, dtype=np.int8))
