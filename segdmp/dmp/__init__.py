"""Kulvicius-style dynamic movement primitives: learned, joined, generalised (paper Sec. III).

The formulation of the paper (after Kulvicius et al. 2012): a sigmoidal canonical system
(eq. 6), a third-order transformation system whose reference ramps from start to goal (eqs.
1-3), time-based Gaussian kernels (eqs. 7-8), delta-rule or least-squares learning (eq. 9),
quaternion orientation (eqs. 4-5), joining of several primitives into one (eqs. 10-12) and
force coupling at the output (eqs. 13-14). The Ijspeert formulation (:class:`IjspeertDMP`)
sits beside it as the baseline. Pure numpy/scipy.

Example
-------
>>> import numpy as np
>>> from segdmp.dmp import DMP
>>> t = np.linspace(0.0, 2.0, 251)
>>> y = np.stack([np.sin(t), t**2], axis=1)
>>> dmp = DMP.fit(t, y, n_kernels=30)
>>> bool(np.sqrt(np.mean((dmp.rollout().y - y) ** 2)) < 1e-3)
True
"""

from segdmp.dmp._canonical import ExponentialCanonical, SigmoidalCanonical
from segdmp.dmp._cartesian import CartesianDMP
from segdmp.dmp._coupling import (
    ForceCoupling,
    ObstacleField,
    ObstacleGradientField,
    minimum_clearance,
)
from segdmp.dmp._dmp import DMP
from segdmp.dmp._examples import PickAndPlace, pick_and_place
from segdmp.dmp._ijspeert import IjspeertDMP
from segdmp.dmp._join import join
from segdmp.dmp._kernels import TimeKernels
from segdmp.dmp._orientation import orientation_error
from segdmp.dmp._quaternion_dmp import QuaternionDMP
from segdmp.dmp._results import PoseTrajectory, Trajectory
from segdmp.dmp._runner import Runner, Setpoint
from segdmp.dmp._system import Settings
from segdmp.dmp._transformation import SpringDamper
from segdmp.dmp._validate import DMPInputError

__all__ = [
    "DMP",
    "QuaternionDMP",
    "CartesianDMP",
    "IjspeertDMP",
    "join",
    "Trajectory",
    "PoseTrajectory",
    "Runner",
    "Setpoint",
    "ForceCoupling",
    "ObstacleField",
    "ObstacleGradientField",
    "minimum_clearance",
    "orientation_error",
    "Settings",
    "SpringDamper",
    "SigmoidalCanonical",
    "ExponentialCanonical",
    "TimeKernels",
    "DMPInputError",
    "PickAndPlace",
    "pick_and_place",
]
