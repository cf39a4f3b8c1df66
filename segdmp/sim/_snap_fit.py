"""The snap fit's physics: the force of a :class:`~segdmp.sim.Detent` on the part, every step.

Rigid boxes cannot flex, so a snap fit is a force on the part along the fixture axis (the base
z axis: fixtures only turn about the vertical), from the detent's profile and the state of its
sticking spring (:meth:`segdmp.sim.Detent.step`). It acts only while the part is on the fixture's
axis (within the chamfer) and deep enough to feel the ramp.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from segdmp.sim._workpieces import Workpiece

__all__ = ["SnapFit"]

_REACH_MARGIN_M = 0.005
"""How far above the ramp the part may be for the snap to be checked every physics step; the
part moves far less than this in one 8 ms tick."""


class SnapFit:
    """The detent of one workpiece in one cell.

    Parameters
    ----------
    client : pybullet_utils.bullet_client.BulletClient
    part : int
        The part's body id.
    piece : Workpiece
        Must have a :attr:`Workpiece.detent`.
    fixture_position_m : (3,)
        The fixture frame's origin, base frame.
    fixture_rotation : (3, 3)
        The fixture frame's orientation (a turn about the vertical).
    """

    def __init__(
        self,
        client,
        part: int,
        piece: Workpiece,
        fixture_position_m: np.ndarray,
        fixture_rotation: np.ndarray,
    ) -> None:
        if piece.detent is None:
            raise ValueError(f"workpiece {piece.name!r} has no snap fit")
        self._piece = piece
        self._part = part
        self._fixture_position_m = fixture_position_m
        self._fixture_rotation = fixture_rotation
        import pybullet

        self._world_frame = pybullet.WORLD_FRAME
        # direct bindings: these run every physics step (BulletClient wraps every call)
        self._base_pose = functools.partial(
            pybullet.getBasePositionAndOrientation, physicsClientId=client._client
        )
        self._apply_force = functools.partial(
            pybullet.applyExternalForce, physicsClientId=client._client
        )
        self._anchor_m: float | None = None  # depth of the sticking spring's anchor

    def within_reach(self) -> bool:
        """Can the snap act during this tick? Checked once per tick; outside its reach the
        force is zero and the sticking spring is reset, exactly as stepping it would leave it."""
        detent = self._piece.detent
        pos, _ = self._base_pose(self._part)
        depth = self._fixture_position_m[2] - pos[2]
        if depth > detent.crest_depth_m - detent.width_m - _REACH_MARGIN_M:
            return True
        self._anchor_m = None
        return False

    def apply(self) -> None:
        """Apply this physics step's snap force to the part (none off the fixture's axis)."""
        pos, _ = self._base_pose(self._part)
        rel = self._fixture_rotation.T @ (np.asarray(pos) - self._fixture_position_m)
        piece = self._piece
        if math.hypot(rel[0], rel[1]) > 0.5 * piece.clearance_m + piece.chamfer_m:
            self._anchor_m = None
            return
        force, self._anchor_m = piece.detent.step(-rel[2], self._anchor_m)
        if force != 0.0:
            self._apply_force(self._part, -1, [0.0, 0.0, force], list(pos), self._world_frame)
