"""Still images of the cell from pybullet's TinyRenderer (CPU, headless), for matplotlib."""

from __future__ import annotations

import numpy as np

from segdmp.sim._cell import Cell
from segdmp.sim._config import CellConfig


def render_still(
    task: str = "usb",
    joint_positions_rad=None,
    width: int = 320,
    height: int = 240,
    target_m=(0.3, 0.0, 0.2),
    distance_m: float = 1.5,
    yaw_deg: float = 120.0,
    pitch_deg: float = -25.0,
    goal_offset_m=(0.0, 0.0, 0.0),
) -> np.ndarray:
    """An RGB image (height, width, 3) uint8 of the cell with ``task``'s workpieces.

    Parameters
    ----------
    joint_positions_rad : (6,), optional
        Arm pose to draw (e.g. ``demo.joint_positions_rad[k]``); the home pose when None.
    width, height : int
        Image size in pixels (TinyRenderer takes ~25 ms at 320 x 240).
    target_m, distance_m, yaw_deg, pitch_deg
        The camera, orbiting ``target_m``.
    """
    if not (16 <= width <= 2048 and 16 <= height <= 2048):
        raise ValueError(f"image size {width} x {height} must be 16..2048 pixels per side")
    cell = Cell(CellConfig(task, goal_offset_m=goal_offset_m, visuals=True))
    try:
        if joint_positions_rad is not None:
            q = np.asarray(joint_positions_rad, dtype=np.float64)
            if q.shape != (6,) or not np.all(np.isfinite(q)):
                raise ValueError(f"joint_positions_rad must be 6 finite angles, got {q.shape}")
            cell.reset_arm(q)
        c = cell.client
        view = c.computeViewMatrixFromYawPitchRoll(
            list(target_m), distance_m, yaw_deg, pitch_deg, 0.0, 2
        )
        projection = c.computeProjectionMatrixFOV(45.0, width / height, 0.05, 5.0)
        _, _, rgba, _, _ = c.getCameraImage(
            width, height, view, projection, renderer=c.ER_TINY_RENDERER
        )
        image = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
        return image[:, :, :3].copy()
    finally:
        cell.close()
