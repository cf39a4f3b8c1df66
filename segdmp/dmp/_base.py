"""What every Kulvicius-style primitive shares: timing, settings, fitting, generalisation.

Subclasses (:class:`~segdmp.dmp.DMP`, :class:`~segdmp.dmp.QuaternionDMP`,
:class:`~segdmp.dmp.CartesianDMP`) only translate between their user-facing coordinates
(positions, quaternions, poses) and the linear coordinates of the :class:`SegmentedSystem`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.dmp import _system
from segdmp.dmp import _validate as check
from segdmp.dmp._canonical import SegmentClock
from segdmp.dmp._moves import SegmentMove, apply_moves
from segdmp.dmp._system import SegmentedSystem, Settings

__all__ = ["SegmentedPrimitive", "make_settings", "rollout_times"]


def make_settings(settings: Settings | None, n_kernels: int | None) -> Settings:
    """``settings`` (default :class:`Settings`) with ``n_kernels`` put in when given."""
    settings = Settings() if settings is None else settings
    if not isinstance(settings, Settings):
        raise TypeError(f"settings: must be a segdmp.dmp.Settings, got {type(settings).__name__}")
    if n_kernels is not None:
        # TimeKernels refuses a fraction (2.7 kernels is a mistake, not 2)
        kernels = dataclasses.replace(settings.kernels, n_kernels=n_kernels)
        settings = dataclasses.replace(settings, kernels=kernels)
    return settings


def rollout_times(t_s, demo_t_s: np.ndarray | None, real_duration_s: float) -> np.ndarray:
    """The times to roll out on: ``t_s``, or the demonstration's sample spacing over the
    (possibly rescaled) duration."""
    if t_s is not None:
        return check.times(t_s, "t_s")
    if demo_t_s is None:
        raise ValueError("t_s: this primitive has no demonstration time base; pass t_s")
    dt = float(np.median(np.diff(demo_t_s)))
    if abs(real_duration_s - demo_t_s[-1]) < 1e-12:
        return demo_t_s.copy()
    n = int(np.floor(real_duration_s / dt + 1e-9)) + 1
    t = np.arange(n) * dt
    return t if t[-1] >= real_duration_s - 1e-12 else np.append(t, real_duration_s)


@dataclasses.dataclass(frozen=True, eq=False)
class SegmentedPrimitive:
    """A fitted primitive: its linear system and the demonstration it was fitted to.

    Attributes
    ----------
    system : SegmentedSystem
        Durations, start, goals and weights in linear coordinates.
    demo_t_s : (N,) array or None
        The training demonstration's times, from 0 (a joined primitive: all segments').
    demo_values : (N, D) array or None
        The training demonstration in linear coordinates (kept so :func:`~segdmp.dmp.join`
        can refit the joined weights).
    moves : tuple of SegmentMove
        Rigid moves of segments, applied to the output in order (see :mod:`._moves`).
    """

    system: SegmentedSystem
    demo_t_s: np.ndarray | None = None
    demo_values: np.ndarray | None = None
    moves: tuple[SegmentMove, ...] = ()

    def __post_init__(self) -> None:
        for name in ("demo_t_s", "demo_values"):
            value = getattr(self, name)
            if value is not None:
                arr = np.array(value, dtype=np.float64)
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)

    # -- timing and structure -------------------------------------------------------------
    @property
    def settings(self) -> Settings:
        """Spring-damper, canonical system, kernels and integration step."""
        return self.system.settings

    @property
    def n_segments(self) -> int:
        """Number of joined segments (1 for a primitive fitted directly)."""
        return self.system.n_segments

    @property
    def durations_s(self) -> np.ndarray:
        """Duration ``T_j`` of each segment, s."""
        return self.system.durations_s.copy()

    @property
    def duration_s(self) -> float:
        """Total duration ``T' = sum T_j``, s."""
        return float(np.sum(self.system.durations_s))

    @property
    def weights(self) -> np.ndarray:
        """Kernel weights ``(m * n, D)`` in acceleration units (m/s^2 or rad/s^2)."""
        return self.system.weights.copy()

    # -- the parts, for plotting and teaching ---------------------------------------------
    def components(self, t_s, tau=1.0) -> dict[str, np.ndarray]:
        """The dynamical systems' signals at times ``t_s`` (from the primitive's start).

        Returns a dict of arrays: ``"phase_s"`` (phase time, the demonstration's seconds),
        ``"canonical"`` (v, eq. 6), ``"kernels"`` (normalised activations psi_i / sum psi, eq.
        8, shape (N, m * n)), ``"reference"`` (r, eqs. 3 / 12, in linear coordinates) and
        ``"forcing"`` (f, eq. 7).
        """
        t = check.times(t_s, "t_s", min_samples=1)
        taus = _system.as_taus(tau, self.n_segments)
        s = self.system
        clock = SegmentClock(s.durations_s, taus)
        phase = clock.phase(t - t[0])
        v = s.settings.canonical.value(phase, self.duration_s)
        kernels = s.settings.kernels.normalised(phase, s.durations_s)
        return {
            "phase_s": phase,
            "canonical": v,
            "kernels": kernels,
            "reference": _system.reference(phase, s.durations_s, s.start, s.goals),
            "forcing": (kernels * v[:, None]) @ s.weights,
        }

    def _with_system(self, system: SegmentedSystem):
        return dataclasses.replace(self, system=system)

    def _segment(self, segment: int) -> int:
        m = self.n_segments
        if int(segment) != segment or not -m <= segment < m:
            raise IndexError(f"segment: must be an index into the {m} segments, got {segment!r}")
        return int(segment) % m

    def _simulate(self, t_s, tau, start_velocity):
        taus = _system.as_taus(tau, self.n_segments)
        t = rollout_times(t_s, self.demo_t_s, _system.real_duration(self.system, taus))
        v0 = (
            np.zeros(self.system.n_dims)
            if start_velocity is None
            else check.vector(start_velocity, self.system.n_dims, "start_velocity")
        )
        y, v = _system.simulate(self.system, t - t[0], taus, v0)
        clock = SegmentClock(self.system.durations_s, taus)
        phase = clock.phase(t - t[0])
        rate = 1.0 / taus[clock.segment_of(t - t[0])]
        return t, y, v, phase, rate

    # -- rigid segment moves (see _moves) -------------------------------------------------
    def _block(self, segment) -> tuple[int, int]:
        """``(first, last)`` of a segment index or a run of consecutive indices."""
        if isinstance(segment, (int, np.integer)):
            j = self._segment(segment)
            return j, j
        indices = sorted(self._segment(int(k)) for k in segment)
        if not indices or indices != list(range(indices[0], indices[-1] + 1)):
            raise ValueError(f"segment: give one index or consecutive indices, got {segment!r}")
        return indices[0], indices[-1]

    def _end_positions(self) -> np.ndarray:
        """Start and goal positions ``(m + 1, D)`` (segment moves applied)."""
        raise NotImplementedError(f"{type(self).__name__} has no segment moves")

    def _with_move(self, segment, offset, rotation_vector, centre):
        first, last = self._block(segment)
        # The junctions as they are now (after earlier moves): the pivots of the blends.
        ends = self._end_positions()
        move = SegmentMove(
            first, last, offset, rotation_vector, centre, ends[first].copy(), ends[last + 1].copy()
        )
        return dataclasses.replace(self, moves=self.moves + (move,))

    def _moved(self, phase, rate, y, v, q=None, w=None, dims=slice(None)):
        if not self.moves:
            return y, v, q, w
        y, v = y.copy(), v.copy()
        y[:, dims], v[:, dims], q, w = apply_moves(
            self.moves, phase, rate, self.system.durations_s, y[:, dims], v[:, dims], q, w
        )
        return y, v, q, w

    def _segment_end_phases(self) -> np.ndarray:
        return np.cumsum(self.system.durations_s)

    # -- linear-coordinate generalisation (subclasses wrap these) -------------------------
    def _translate_linear(self, offset: np.ndarray, dims: slice) -> SegmentedSystem:
        """The whole system translated in the dimensions ``dims`` (start and every goal)."""
        start = self.system.start.copy()
        goals = self.system.goals.copy()
        start[dims] += offset
        goals[:, dims] += offset
        return self.system.replace(start=start, goals=goals)

    def _rotate_weights(self, matrix: np.ndarray, dims: slice) -> np.ndarray:
        """All weights with their ``dims`` columns (vectors in the base frame) rotated."""
        weights = self.system.weights.copy()
        weights[:, dims] = weights[:, dims] @ matrix.T
        return weights


def refit(primitive, method: str = "lstsq", iterations: int = 300, learning_rate=None):
    """The same structure with weights fitted again on ``primitive.demo_values``."""
    system = primitive.system
    weights = _system.fit_weights(
        system.settings,
        system.durations_s,
        system.start,
        system.goals,
        primitive.demo_t_s,
        primitive.demo_values,
        method=method,
        iterations=iterations,
        learning_rate=learning_rate,
        initial_weights=system.weights if method == "delta" else None,
    )
    return dataclasses.replace(primitive, system=system.replace(weights=weights))
