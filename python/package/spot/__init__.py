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

import numpy as _np

InvalidArgument.__module__ = "spot"

__version__ = _core.version()


def _dimension(name, v):
    """int(v), or TypeError naming the argument (None, text, NaN, inf: not a size)."""
    try:
        return int(v)
    except (TypeError, ValueError, OverflowError):
        raise TypeError("grid: %s: expected an integer, got %r" % (name, v)) from None


def grid(ny, nx, value=0.0):
    """A new (ny, nx) float32 grid laid out as spot::Grid: rows 64-byte aligned
    and padded to padded_stride(nx) floats (padding 0), returned as the
    (ny, nx) view. Any float32 array with contiguous rows works with the
    kernels; this layout is the one on which the fast kernels give exactly the
    C++ tools' results (GaussianDiffusion's SIMD path for aligned rows and the
    one for unaligned rows can differ in the last bit)."""
    ny, nx = _dimension("ny", ny), _dimension("nx", nx)
    if ny < 0 or nx < 0:
        raise InvalidArgument("grid: ny, nx must be >= 0 (got (%d, %d))" % (ny, nx))
    stride = _core.padded_stride(nx)
    buf = _np.zeros(ny * stride + 16, _np.float32)
    off = (-(buf.ctypes.data % 64) // 4) % 16
    view = buf[off:off + ny * stride].reshape(ny, stride)[:, :nx]
    view[...] = value
    return view


def as_grid(array):
    """A copy of a 2-D array as float32 in the layout of grid()."""
    a = _np.asarray(array)
    if a.ndim != 2:
        raise InvalidArgument("as_grid: expected a 2-D array, got %d dimension(s)" % a.ndim)
    g = grid(*a.shape)
    g[...] = a
    return g
__all__ = [n for n in dir(_core) if not n.startswith("_") and n != "sim"] + ["sim", "grid", "as_grid"]
