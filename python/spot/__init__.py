"""SPOT kernels: observation-aware UAV planning, Python bindings of the C++ library.

Grids are float32 numpy arrays of shape (ny, nx), ``array[j, i]`` = cell (i, j),
with contiguous rows; the kernels read and write them in place (zero-copy).
``origin`` is the world (x, y) of cell (0, 0)'s lower-left corner, ``resolution``
the cell side in m. Invalid parameters raise :class:`spot.InvalidArgument`
(a ``ValueError``) with the C++ message; a wrong dtype or ``None`` raises
``TypeError`` naming the argument. See docs/python.md.

    import spot
    mp = numpy.full((200, 200), 0.2, numpy.float32)
    spot.predict_potential_belief(mp, spot.BeliefParams(), 0.1, spot.GaussianDiffusion())
"""
from . import _core
from ._core import *  # noqa: F401,F403  (the kernels, the Planner, the parameter structs)
from ._core import InvalidArgument, version  # noqa: F401  (explicit for linters)
from . import sim  # noqa: F401  (spot.sim: the simulator)

__version__ = _core.version()
__all__ = [n for n in dir(_core) if not n.startswith("_") and n != "sim"] + ["sim"]
