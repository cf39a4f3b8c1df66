"""Complete versus piecewise GMM/GMR models of a set of demonstrations (the report, Sec. 5.4).

*Complete*: every demonstration is resampled to 200 points on its phase
:math:`s = (t - t_0) / T \\in [0, 1]` and one GMM is fitted to the stacked ``[s, x, y, z]``
rows. *Piecewise*: every segment is resampled to 100 points on its own phase, and one GMM is
fitted per *segment slot* (the first segment of every demonstration, the second, ...). K is
chosen by BIC for each model.

Errors are the mean Euclidean distance, in millimetres, between the GMR mean and the resampled
demonstration at the same phase. The report fitted one GMM to all segments pooled together and
compared its output, stretched to a whole demonstration, with complete demonstrations: two
different things on two different time bases. Here each model is scored on what it models, and
``complete_on_segments_error_mm`` scores the complete model on exactly the points the piecewise
one is scored on, which is the like-for-like comparison.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from segdmp.compare._gmm import GMR, BICSelection, select_gmm_by_bic
from segdmp.data import Demonstration

__all__ = ["GMRComparison", "compare_complete_vs_piecewise", "resample_on_phase"]


@dataclasses.dataclass(frozen=True)
class GMRComparison:
    """The outcome of :func:`compare_complete_vs_piecewise`.

    Attributes
    ----------
    k_complete : int
        BIC's K for the complete model.
    k_piecewise : list of int
        BIC's K for each segment slot's model.
    complete_error_mm : float
        Mean over demonstrations of the mean distance (200 points each), mm.
    piecewise_error_mm : float
        Mean over the modelled segments of the mean distance (100 points each), mm; NaN when no
        slot has two or more segments.
    complete_on_segments_error_mm : float
        The complete model scored on the same segment points as the piecewise one, mm.
    complete_error_per_demo_mm : (K,) array
    bic_complete : BICSelection
    bic_piecewise : list of BICSelection
    complete_model : GMR
    piecewise_models : list of GMR
    n_samples_complete, n_samples_piecewise : int
        Rows the GMMs were fitted to (the report: 2,200 and 800).
    excluded_segments : int
        Segments in slots that fewer than two demonstrations reach (not modelled).
    """

    k_complete: int
    k_piecewise: list[int]
    complete_error_mm: float
    piecewise_error_mm: float
    complete_on_segments_error_mm: float
    complete_error_per_demo_mm: np.ndarray
    bic_complete: BICSelection
    bic_piecewise: list[BICSelection]
    complete_model: GMR
    piecewise_models: list[GMR]
    n_samples_complete: int
    n_samples_piecewise: int
    excluded_segments: int


def resample_on_phase(
    t_s: np.ndarray,
    position_m: np.ndarray,
    n_points: int,
    t_range_s: tuple[float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Positions at ``n_points`` equally spaced times over ``t_range_s``, and their phase.

    The phase is :math:`s = (t - t_a) / (t_b - t_a)` for ``t_range_s = (t_a, t_b)`` (default: the
    whole recording); positions are linearly interpolated on the recorded clock.
    """
    t = np.asarray(t_s, dtype=np.float64)
    t_a, t_b = (t[0], t[-1]) if t_range_s is None else t_range_s
    grid = np.linspace(t_a, t_b, n_points)
    pos = np.column_stack([np.interp(grid, t, position_m[:, d]) for d in range(3)])
    return (grid - t_a) / (t_b - t_a), pos


def compare_complete_vs_piecewise(
    demos: Sequence[Demonstration],
    segments: Sequence[Sequence],
    *,
    n_points_complete: int = 200,
    n_points_segment: int = 100,
    k_range: Sequence[int] = range(1, 16),
    seed: int = 0,
    progress: bool = False,
) -> GMRComparison:
    """Fit and score the complete and piecewise GMM/GMR models (see the module docstring).

    Parameters
    ----------
    demos : sequence of Demonstration
    segments : sequence of sequences
        For each demonstration, its segments in time order: objects with ``start`` and
        ``stop`` sample indices (e.g. :class:`segdmp.segment.Segment`) or ``(start, stop)``
        pairs, half-open.
    n_points_complete, n_points_segment : int
        Resampling sizes (the report: 200 and 100).
    k_range : sequence of int
        K values BIC chooses from.
    seed : int
        Seed of every GMM fit.
    progress : bool
        Show tqdm bars over the BIC sweeps.
    """
    if len(demos) < 2 or len(segments) != len(demos):
        raise ValueError(
            f"compare_complete_vs_piecewise: needs >= 2 demonstrations and one segment list per "
            f"demonstration, got {len(demos)} and {len(segments)}"
        )
    ranges = [[_bounds(s, demo) for s in segs] for demo, segs in zip(demos, segments, strict=True)]

    complete = [resample_on_phase(d.t_s, d.position_m, n_points_complete) for d in demos]
    data_complete = np.vstack([np.column_stack([s, p]) for s, p in complete])
    bic_complete = select_gmm_by_bic(
        data_complete, k_range, seed=seed, progress="BIC, complete" if progress else None
    )
    model_complete = GMR.from_sklearn(bic_complete.model, input_range=[[0.0], [1.0]])
    per_demo = np.array([_mean_distance_mm(model_complete, s, p) for s, p in complete])

    n_slots = max((len(r) for r in ranges), default=0)
    bic_piecewise, models, errors, complete_errors = [], [], [], []
    rows, excluded = 0, 0
    for slot in range(n_slots):
        members = [(demo, r[slot]) for demo, r in zip(demos, ranges, strict=True) if len(r) > slot]
        if len(members) < 2:
            excluded += len(members)
            continue
        samples = []
        for demo, (start, stop) in members:
            window = (float(demo.t_s[start]), float(demo.t_s[stop - 1]))
            s, p = resample_on_phase(demo.t_s, demo.position_m, n_points_segment, window)
            samples.append((s, p))
            # The same points on the complete model's phase axis.
            s_complete = (np.linspace(*window, n_points_segment) - demo.t_s[0]) / demo.duration_s
            complete_errors.append(_mean_distance_mm(model_complete, s_complete, p))
        data = np.vstack([np.column_stack([s, p]) for s, p in samples])
        rows += data.shape[0]
        label = f"BIC, segment {slot + 1}" if progress else None
        selection = select_gmm_by_bic(data, k_range, seed=seed, progress=label)
        model = GMR.from_sklearn(selection.model, input_range=[[0.0], [1.0]])
        bic_piecewise.append(selection)
        models.append(model)
        errors.extend(_mean_distance_mm(model, s, p) for s, p in samples)

    return GMRComparison(
        k_complete=bic_complete.k,
        k_piecewise=[b.k for b in bic_piecewise],
        complete_error_mm=float(np.mean(per_demo)),
        piecewise_error_mm=float(np.mean(errors)) if errors else float("nan"),
        complete_on_segments_error_mm=(
            float(np.mean(complete_errors)) if complete_errors else float("nan")
        ),
        complete_error_per_demo_mm=per_demo,
        bic_complete=bic_complete,
        bic_piecewise=bic_piecewise,
        complete_model=model_complete,
        piecewise_models=models,
        n_samples_complete=int(data_complete.shape[0]),
        n_samples_piecewise=rows,
        excluded_segments=excluded,
    )


def _bounds(segment, demo: Demonstration) -> tuple[int, int]:
    start, stop = (segment.start, segment.stop) if hasattr(segment, "start") else segment
    start, stop = int(start), int(stop)
    if not 0 <= start < stop - 1 < demo.n_samples:
        raise ValueError(
            f"{demo.source}: segment [{start}, {stop}) is not a range of >= 2 samples in "
            f"[0, {demo.n_samples}]"
        )
    return start, stop


def _mean_distance_mm(model: GMR, phase: np.ndarray, position_m: np.ndarray) -> float:
    mean, _ = model.predict(phase)
    return float(np.mean(np.linalg.norm(mean - position_m, axis=1)) * 1000.0)
