"""3-D TCP paths in matplotlib, styled like the paper's trajectory figures."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["plot_path_3d"]


def plot_path_3d(
    ax,
    positions_m: np.ndarray,
    phase: np.ndarray | None = None,
    label: str | None = None,
    color: str | Sequence[float] | None = None,
    mark_ends: bool = True,
    linewidth: float = 1.5,
):
    """Draw a TCP path on a 3-D axes (``projection="3d"``), in metres.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        Target axes.
    positions_m : (N, 3) array
        TCP positions, metres.
    phase : (N,) int array, optional
        :class:`segdmp.data.Phase` codes; when given, each phase is drawn in its colour
        (:data:`segdmp.data.PHASE_COLOURS`) and named in the legend.
    label : str, optional
        Legend label of a single-colour path.
    color : colour, optional
        Colour of a single-colour path.
    mark_ends : bool
        Mark the start (circle) and the end (cross), as the paper's figures do.

    Returns
    -------
    list of the artists added.
    """
    from segdmp.data import PHASE_COLOURS, Phase

    p = np.asarray(positions_m, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 2:
        raise ValueError(f"positions_m must have shape (N >= 2, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("positions_m holds NaN or inf")
    artists = []
    if phase is not None:
        codes = np.asarray(phase)
        if codes.shape != (p.shape[0],):
            raise ValueError(f"phase must have shape ({p.shape[0]},), got {codes.shape}")
        # Runs of equal phase, each extended by one sample so the line has no gaps.
        edges = np.flatnonzero(np.diff(codes)) + 1
        starts, stops = np.r_[0, edges], np.r_[edges, p.shape[0]]
        named = set()
        for a, b in zip(starts, stops, strict=True):
            code = Phase(int(codes[a]))
            seg = p[a : min(b + 1, p.shape[0])]
            name = code.name.lower().replace("_", " ")
            (line,) = ax.plot(
                *seg.T,
                color=PHASE_COLOURS[code],
                linewidth=linewidth,
                label=None if code in named else name,
            )
            named.add(code)
            artists.append(line)
    else:
        (line,) = ax.plot(*p.T, color=color, label=label, linewidth=linewidth)
        artists.append(line)
        color = line.get_color()
    if mark_ends:
        c = "k" if phase is not None else color
        artists.append(ax.scatter(*p[0], marker="o", color=c, s=25, depthshade=False))
        artists.append(ax.scatter(*p[-1], marker="x", color=c, s=35, depthshade=False))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    span = np.maximum(np.ptp(p, axis=0), 1e-3)
    ax.set_box_aspect(span)
    return artists
