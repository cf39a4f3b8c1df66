"""The nine demonstration signals over time, styled like the paper's signal figures.

The paper's CNN reads forces :math:`F_{x,y,z}`, torques :math:`T_{x,y,z}` and TCP velocities
:math:`V_{x,y,z}` (Sec. IV-A); :func:`plot_signals` draws them on three stacked axes sharing the
time axis, with the ground-truth task phases shaded and the gripper events marked.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from segdmp.data import Demonstration, DemonstrationError, Phase

__all__ = ["plot_signals"]

_COMPONENT_COLOURS = ("tab:red", "tab:green", "tab:blue")


def plot_signals(
    demo: Demonstration,
    axes=None,
    time_range_s: tuple[float, float] | None = None,
    shade_phases: bool = True,
    mark_gripper: bool = True,
    markers: Mapping[str, int] | None = None,
):
    """Plot ``Fx..Fz`` [N], ``Tx..Tz`` [N m] and ``Vx..Vz`` [m/s] against time.

    Parameters
    ----------
    demo : Demonstration
        Needs ``force_N``, ``torque_Nm`` and ``linear_velocity_mps``.
    axes : sequence of 3 matplotlib axes, optional
        Where to draw; a new figure (10 x 6 in) with three stacked axes when None.
    time_range_s : (start, stop), optional
        Show only this window, seconds from the first sample.
    shade_phases : bool
        Shade each run of ground-truth ``phase`` in its :data:`segdmp.data.PHASE_COLOURS`
        colour (when the demonstration has a phase channel).
    mark_gripper : bool
        Draw a vertical line at each change of ``gripper_command`` (solid: close, dashed: open).
    markers : mapping of label to sample index, optional
        Further vertical lines, e.g. ``{"contact onset": k}``.

    Returns
    -------
    array of the three axes.
    """
    import matplotlib.pyplot as plt

    from segdmp.data import PHASE_COLOURS

    missing = [
        name
        for name in ("force_N", "torque_Nm", "linear_velocity_mps")
        if getattr(demo, name) is None
    ]
    if missing:
        raise DemonstrationError(f"{demo.source}: plot_signals needs {', '.join(missing)}")
    if axes is None:
        _, axes = plt.subplots(3, 1, sharex=True, figsize=(10, 6), constrained_layout=True)
    axes = np.asarray(axes).ravel()
    if axes.shape != (3,):
        raise ValueError(f"axes must be 3 matplotlib axes, got {axes.shape[0]}")
    t = demo.t_s - demo.t_s[0]
    if time_range_s is not None:
        start_s, stop_s = (float(v) for v in time_range_s)
        if not (np.isfinite(start_s) and np.isfinite(stop_s) and start_s < stop_s):
            raise ValueError(
                f"time_range_s must be (start, stop) with start < stop, got {time_range_s}"
            )
    else:
        start_s, stop_s = 0.0, float(t[-1])
    n = demo.n_samples
    markers = dict(markers or {})
    for label, index in markers.items():
        if not (isinstance(index, (int, np.integer)) and 0 <= index < n):
            raise ValueError(f"marker {label!r} must be a sample index in [0, {n}), got {index!r}")

    groups = (
        (demo.force_N, ("$F_x$", "$F_y$", "$F_z$"), "force [N]"),
        (demo.torque_Nm, ("$T_x$", "$T_y$", "$T_z$"), "torque [N m]"),
        (demo.linear_velocity_mps, ("$V_x$", "$V_y$", "$V_z$"), "velocity [m/s]"),
    )
    component_handles = []
    for ax, (values, names, ylabel) in zip(axes, groups, strict=True):
        handles = []
        for column, (name, colour) in enumerate(zip(names, _COMPONENT_COLOURS, strict=True)):
            (line,) = ax.plot(t, values[:, column], color=colour, linewidth=0.8, label=name)
            handles.append(line)
        component_handles.append(handles)
        ax.set_ylabel(ylabel)
        ax.grid(True, linewidth=0.3, alpha=0.5)

    context_handles = []  # phases and events, one legend entry each, above the figure
    if shade_phases and demo.phase is not None:
        codes = demo.phase
        edges = np.flatnonzero(np.diff(codes)) + 1
        starts, stops = np.r_[0, edges], np.r_[edges, n]
        named: set[Phase] = set()
        for a, b in zip(starts, stops, strict=True):
            code = Phase(int(codes[a]))
            span_end = t[b] if b < n else t[-1]
            for ax in axes:
                patch = ax.axvspan(t[a], span_end, color=PHASE_COLOURS[code], alpha=0.12, lw=0)
            if code not in named:
                patch.set_label(code.name.lower().replace("_", " "))
                context_handles.append(patch)
                named.add(code)

    lines: list[tuple[float, str, str, str]] = []  # (time, style, colour, label)
    if mark_gripper and demo.gripper_command is not None:
        cmd = demo.gripper_command
        for k in np.flatnonzero(np.diff(cmd)) + 1:
            close = cmd[k] == 1
            lines.append((t[k], "-" if close else "--", "k", "grasp" if close else "release"))
    for label, index in markers.items():
        lines.append((t[int(index)], ":", "tab:purple", label))
    labelled: set[str] = set()
    for time, style, colour, label in lines:
        for ax in axes:
            line = ax.axvline(time, linestyle=style, color=colour, linewidth=1.0)
        if label not in labelled:
            line.set_label(label)
            context_handles.append(line)
            labelled.add(label)

    for ax, handles in zip(axes, component_handles, strict=True):
        ax.legend(handles=handles, loc="upper right", fontsize="small", ncol=3)
    if context_handles:
        axes[0].add_artist(axes[0].get_legend())
        axes[0].legend(
            handles=context_handles,
            loc="lower left",
            bbox_to_anchor=(0.0, 1.02),
            ncol=min(len(context_handles), 5),
            fontsize="small",
            frameon=False,
        )
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(start_s, stop_s)
    return axes
