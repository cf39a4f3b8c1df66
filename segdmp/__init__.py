"""segdmp: robot learning from demonstration for assembly, as a course kit.

The numeric core (:mod:`segdmp.dmp`, :mod:`segdmp.compare`, :mod:`segdmp.data`) is pure
numpy/scipy; :mod:`segdmp.cnn` adds torch and :mod:`segdmp.sim` adds pybullet. Importing
``segdmp`` itself imports neither.

Conventions used throughout the kit (stated once here):

- SI units: metres, seconds, newtons, newton metres, radians. Names carry the unit where it is
  not obvious (``t_s``, ``position_m``, ``force_N``).
- Quaternions are ``[w, x, y, z]`` (scalar first), unit norm.
- Frames: positions and orientations of the tool centre point (TCP) are in the robot base frame;
  forces and torques are measured in the tool frame.
"""

from segdmp._version import __version__

__all__ = ["__version__"]
