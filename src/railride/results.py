"""Result objects: sampled signals with units and the metadata that produced them.

A :class:`SimulationResult` is data, never a plot. Both the 9-DOF model and the 3-D model
return it, so comfort metrics and plotting serve both. Files are written atomically (a
temporary file in the same folder, then ``os.replace``), so an interrupted write never
leaves a half-written result.
"""

from __future__ import annotations

import json
import os
import platform
import tempfile
from dataclasses import dataclass, field
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

import numpy as np

_VERSIONED = ("railride", "numpy", "scipy", "control", "slycot", "exudyn", "trimesh", "numba")


def package_versions() -> dict[str, str]:
    """Versions of Python and of the packages that shape the results."""
    out = {"python": platform.python_version()}
    for name in _VERSIONED:
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@dataclass(frozen=True)
class SimulationResult:
    """Sampled signals of one simulation.

    Attributes
    ----------
    time_s : sample times [s], shape (n,)
    signals : name -> samples, each shape (n,)
    units : name -> unit string
    metadata : parameters, seed, versions, solver settings (JSON-serialisable)
    diagnostics : typed run diagnostics of the model that produced the result, or None (a
        3-D run: :class:`railride.fmbs.diagnostics.RunDiagnostics`, whose ``to_dict()`` is
        part of ``metadata``); not written to files, so a loaded result has None
    """

    time_s: np.ndarray
    signals: dict[str, np.ndarray]
    units: dict[str, str]
    metadata: dict[str, Any] = field(default_factory=dict)
    diagnostics: Any = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        n = len(self.time_s)
        for name, values in self.signals.items():
            if np.shape(values) != (n,):
                raise ValueError(f"signal {name!r} has shape {np.shape(values)}, expected ({n},)")

    @property
    def fs_hz(self) -> float:
        """Sample rate [Hz] (uniform sampling)."""
        return 1.0 / float(self.time_s[1] - self.time_s[0])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]

    def window(self, start_s: float) -> "SimulationResult":
        """The part of the result from ``start_s`` on (e.g. to drop a settling time)."""
        keep = self.time_s >= start_s - 1e-12
        return SimulationResult(self.time_s[keep], {k: v[keep] for k, v in self.signals.items()},
                                dict(self.units), dict(self.metadata), self.diagnostics)

    def save(self, path: str | Path) -> None:
        """Write to a compressed ``.npz`` file atomically.

        Readable with plain numpy (``allow_pickle=False``)::

            data = np.load(path)
            t = data["time_s"]                      # [s]
            a = data["signal:acc_centre"]           # one array per signal
            names, units = data["names"], data["units"]   # signal names and their units
            meta = json.loads(str(data["metadata"]))      # parameters, versions, solver

        ``_meta`` (JSON of units and metadata) is kept for files of earlier versions.
        """
        arrays = {f"signal:{k}": np.asarray(v) for k, v in self.signals.items()}
        names = list(self.signals)
        meta = json.dumps({"units": self.units, "metadata": self.metadata},
                          default=_json_default)
        extra = {"names": np.array(names, dtype=str),
                 "units": np.array([self.units.get(n, "") for n in names], dtype=str),
                 "metadata": np.array(json.dumps(self.metadata, default=_json_default))}
        write_atomic(path, lambda f: np.savez_compressed(f, time_s=self.time_s,
                                                          _meta=np.array(meta), **extra,
                                                          **arrays))

    @classmethod
    def load(cls, path: str | Path) -> "SimulationResult":
        """Read a file written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["_meta"]))
            signals = {k.split(":", 1)[1]: data[k] for k in data.files if k.startswith("signal:")}
            return cls(data["time_s"], signals, meta["units"], meta["metadata"])

    def save_csv(self, path: str | Path, names: list[str] | None = None) -> None:
        """Write the signals as a CSV table atomically (for spreadsheets).

        One header row, ``time_s`` then ``name [unit]`` per signal (all, or ``names``), one
        row per sample; the metadata is not in the table (it is in :meth:`save`'s file).
        """
        names = list(self.signals) if names is None else list(names)
        unknown = [n for n in names if n not in self.signals]
        if unknown:
            raise KeyError(f"no signal {unknown[0]!r}")
        header = ",".join(["time_s"] + [f"{n} [{self.units.get(n, '')}]" for n in names])
        table = np.column_stack([self.time_s] + [self.signals[n] for n in names])

        def writer(f):
            f.write((header + "\n").encode("utf-8"))
            np.savetxt(f, table, delimiter=",", fmt="%.9g")

        write_atomic(path, writer)


def write_atomic(path: str | Path, writer) -> None:
    """Call ``writer(fileobj)`` on a temporary file next to ``path``, then rename it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            writer(f)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(path: str | Path, data: Any) -> None:
    """Write JSON (UTF-8, indented) atomically."""
    text = json.dumps(data, indent=2, default=_json_default).encode("utf-8")
    write_atomic(path, lambda f: f.write(text))


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
