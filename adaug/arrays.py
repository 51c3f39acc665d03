"""Checked arrays: a value as a finite float matrix or vector of a stated shape.

Every message names the array, the shape expected and the shape found.
"""

from __future__ import annotations

import numpy as np

from adaug.errors import DimensionError


def as_matrix(name: str, value, shape: tuple[int | None, int | None], *,
              vector_ok: bool = False) -> np.ndarray:
    """``value`` as a finite float matrix of ``shape`` (``None``: any size), read-only copy.

    ``vector_ok``: a 1-D ``value`` is accepted where ``shape`` has a dimension of 1 (a row or
    a column given as a vector) and reshaped to it.
    """
    a = np.array(value, dtype=float, copy=True)
    if vector_ok and a.ndim == 1 and 1 in shape:
        a = a.reshape(tuple(-1 if s is None else s for s in shape))
    if a.ndim != 2:
        raise DimensionError(f"{name} must be a matrix of shape {_fmt(shape)}; found an array "
                             f"with {a.ndim} dimension(s), shape {a.shape}")
    for want, got in zip(shape, a.shape, strict=True):
        if want is not None and want != got:
            raise DimensionError(f"incompatible dimensions of {name}; expected {_fmt(shape)} "
                                 f"but found {a.shape}")
    if not np.all(np.isfinite(a)):
        raise DimensionError(f"{name} has non-finite entries: {a}")
    a.setflags(write=False)
    return a


def as_vector(name: str, value, size: int | None) -> np.ndarray:
    """``value`` as a finite float vector of ``size`` (``None``: any), read-only copy."""
    a = np.array(value, dtype=float, copy=True)
    if a.ndim == 0:
        a = a.reshape(1)
    if a.ndim != 1:
        raise DimensionError(f"{name} must be a vector of length {size}; found shape {a.shape}")
    if size is not None and a.size != size:
        raise DimensionError(f"incompatible dimensions of {name}; expected length {size} but "
                             f"found {a.size}")
    if not np.all(np.isfinite(a)):
        raise DimensionError(f"{name} has non-finite entries: {a}")
    a.setflags(write=False)
    return a


def _fmt(shape) -> str:
    return "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
