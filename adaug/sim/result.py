"""The result of a simulation: sample times, named signals and metadata."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from adaug.errors import DimensionError
from adaug.io import new_file_mode, to_jsonable

_METADATA_KEY = "_metadata"


def _frozen(value, dtype=None) -> np.ndarray:
    """A read-only array with the data of ``value``: ``value`` itself when neither it nor any
    array it views can be written (nothing can change it), else a read-only copy."""
    if isinstance(value, np.ndarray) and (dtype is None or value.dtype == dtype):
        a = value
        while isinstance(a, np.ndarray) and not a.flags.writeable:
            if a.base is None:
                return value
            a = a.base
    return np.array(value, dtype=dtype)


@dataclass(frozen=True, eq=False)
class SimResult:
    """Sampled signals of one simulation run.

    Unpacks as ``t, signals = result``; ``result[name]`` is a signal, ``len(result)`` the
    number of samples. Compared by identity (arrays have no single truth value); compare the
    arrays themselves. The arrays are kept read-only (an array nothing can write is kept
    as it is, anything else is copied).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s, strictly increasing.
    signals : mapping str -> array_like, each of shape (N,) or (N, k)
        Recorded signals by name, one row per sample time (stored as a read-only mapping of
        read-only arrays). Names are non-empty, not ``"t"`` and do not start with ``_``.
    metadata : dict, optional
        Free-form description (plant, sample period, component names, divergence, ...),
        copied. Must be JSON-serialisable (numpy arrays and scalars are converted) to be
        saved.

    Raises
    ------
    DimensionError
        ``t`` is not one-dimensional, or a signal does not have one row per sample time.
    ValueError
        ``t`` is not strictly increasing, or a signal name is not allowed.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from adaug.sim import SimResult
    >>> t = 0.5 * np.arange(5)                       # 5 samples, T = 0.5 s
    >>> res = SimResult(t, {"y": np.sin(t), "x": np.stack([t, t ** 2], axis=1)}, {"T": 0.5})
    >>> len(res), res["x"].shape, res.diverged
    (5, (5, 2), False)
    >>> times, signals = res
    >>> float(times[-1]), sorted(signals), res["y"].flags.writeable
    (2.0, ['x', 'y'], False)

    A round trip through a file:

    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     back = SimResult.load(res.save(tmp, "run"))
    >>> bool(np.array_equal(back["x"], res["x"])), back.metadata
    (True, {'T': 0.5})
    """

    t: np.ndarray
    signals: Mapping[str, np.ndarray]
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = _frozen(self.t, float)
        if t.ndim != 1:
            raise DimensionError(f"SimResult: t must be one-dimensional (N,), got shape {t.shape}")
        if t.size > 1 and not np.all(np.diff(t) > 0):
            raise ValueError("SimResult: the sample times t must be strictly increasing")
        t.setflags(write=False)
        signals = {}
        for name, value in self.signals.items():
            if not isinstance(name, str) or not name or name.startswith("_") or name == "t":
                raise ValueError(f"SimResult: signal names must be non-empty strings, not 't' "
                                 f"and not starting with '_'; got {name!r}")
            a = _frozen(value)
            if a.ndim not in (1, 2) or a.shape[0] != t.size:
                raise DimensionError(
                    f"SimResult: signal {name!r} must have shape ({t.size},) or ({t.size}, k) "
                    f"(one row per sample time); found {a.shape}"
                )
            a.setflags(write=False)
            signals[name] = a
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "signals", MappingProxyType(signals))
        object.__setattr__(self, "metadata", dict(self.metadata))

    def __iter__(self) -> Iterator:
        return iter((self.t, self.signals))

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"no signal {name!r}; recorded: {sorted(self.signals)}") from None

    def __len__(self) -> int:
        return self.t.size

    @property
    def diverged(self) -> bool:
        """True when the run stopped because it diverged (``on_divergence="record"``)."""
        return bool(self.metadata.get("diverged", False))

    # ------------------------------------------------------------------ files
    def save(self, directory: str | os.PathLike, stem: str) -> Path:
        """Write ``<directory>/<stem>.npz`` atomically (temporary file, then rename).

        The archive (zip-deflated, ``numpy.savez_compressed``) holds one array per signal
        under its name, ``t``, and the metadata as JSON under ``_metadata``. Read it back with
        :meth:`load`.

        Parameters
        ----------
        directory : path
            Folder of the file; created (with its parents) when missing.
        stem : str
            File name without the ``.npz`` suffix.

        Returns
        -------
        pathlib.Path
            The written file.
        """
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        target = directory / f"{stem}.npz"
        meta = np.array(json.dumps(to_jsonable(self.metadata)))
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{stem}.", suffix=".npz.tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez_compressed(fh, t=self.t, **dict(self.signals),
                                    **{_METADATA_KEY: meta})
            os.chmod(tmp, new_file_mode())
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return target

    @classmethod
    def load(cls, path: str | os.PathLike) -> SimResult:
        """Read a file written by :meth:`save`.

        Parameters
        ----------
        path : path
            The ``.npz`` archive.

        Returns
        -------
        SimResult
            Its times, signals and metadata (empty when the archive has none).

        Raises
        ------
        ValueError
            The archive has no array ``t`` (not a SimResult file).
        """
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        if "t" not in arrays:
            raise ValueError(f"{path}: not a SimResult archive (no array 't')")
        meta = json.loads(str(arrays.pop(_METADATA_KEY))) if _METADATA_KEY in arrays else {}
        return cls(arrays.pop("t"), arrays, meta)

    # ------------------------------------------------------------------ plots
    def plot(self, signals: Sequence[str] | str | None = None, ax=None):
        """Plot signals against time on one axes.

        Parameters
        ----------
        signals : str or sequence of str, optional
            Names to plot (default: all). Columns of an (N, k) signal are labelled with the
            component names in ``metadata["components"][name]`` when present.
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure is made otherwise (works with the Agg backend).

        Returns
        -------
        matplotlib.axes.Axes
        """
        names = list(self.signals) if signals is None else (
            [signals] if isinstance(signals, str) else list(signals))
        for n in names:
            if n not in self.signals:
                raise KeyError(f"no signal {n!r}; recorded: {sorted(self.signals)}")
        if ax is None:
            import matplotlib.pyplot as plt  # matplotlib is imported only to plot

            _, ax = plt.subplots()
        components = self.metadata.get("components", {})
        for n in names:
            a = self.signals[n]
            if a.ndim == 1:
                ax.plot(self.t, a, label=n)
                continue
            labels = components.get(n) or [f"{n}[{i}]" for i in range(a.shape[1])]
            for i in range(a.shape[1]):
                ax.plot(self.t, a[:, i], label=labels[i] if i < len(labels) else f"{n}[{i}]")
        ax.set_xlabel("t [s]")
        ax.legend()
        return ax
