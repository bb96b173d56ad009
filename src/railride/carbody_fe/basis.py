"""Immutable modal basis of the car body for the flexible multibody model, cached on disk.

The cache key is a SHA-256 of everything the basis depends on (vehicle car-body data, mesh
size, number of modes, algorithm version). Files are ``<key>.npz`` in the cache directory:
argument ``cache_dir``, else the environment variable ``RAILRIDE_CACHE_DIR``, else
``~/.cache/railride``, plus ``/modal``. Writes are atomic (temporary file, then
:func:`os.replace`), so a crash or a concurrent run never leaves a half-written basis.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .assembly import DOF_PER_NODE
from .buildup import modal_damping
from .carbody import DEFAULT_MESH_SIZE, CarbodyModel, build_carbody
from .modal import ModalResult

MOUNT_MODE_SHARE = 0.5
"""A mode with at least this share of its kinetic energy in one resiliently mounted item is
labelled as that item's mount mode [-]."""

__all__ = ["ModalBasis", "modal_basis", "basis_from_modes", "default_cache_dir", "cache_key"]

ALGORITHM_VERSION = "carbody_fe-2"  # bump when results of the same inputs change


@dataclass(frozen=True, eq=False)
class ModalBasis:
    """Flexible modes of a free-free body, ready for an FFRF body (SI units).

    Attributes
    ----------
    nodes : (N, 3) node positions, m (body frame: x forward, y left, z up from rail).
    triangles : (E, 3) surface triangles (for drawing).
    nodal_mass : (N,) lumped translational nodal mass, kg (shell share + point masses).
    modes : (N, 3, n) translational mode shapes, mass-normalised w.r.t. the full shell model.
    modal_mass : (n,) ``phi' M phi`` of the full model (1 for mass-normalised modes), kg.
    modal_stiffness : (n,) ``phi' K phi`` of the full model, N/m (``omega^2 * modal_mass``).
    frequencies : (n,) Hz.
    damping : (n,) modal damping ratios.
    labels : mode labels.
    interfaces : ((name, node indices), ...) secondary-suspension and sensor node sets.
    key : content hash the basis is cached under.
    """

    nodes: np.ndarray
    triangles: np.ndarray
    nodal_mass: np.ndarray
    modes: np.ndarray
    modal_mass: np.ndarray
    modal_stiffness: np.ndarray
    frequencies: np.ndarray
    damping: np.ndarray
    labels: tuple[str, ...]
    interfaces: tuple[tuple[str, tuple[int, ...]], ...]
    key: str = ""

    def __post_init__(self) -> None:
        for f in ("nodes", "triangles", "nodal_mass", "modes", "modal_mass", "modal_stiffness",
                  "frequencies", "damping"):
            a = np.array(getattr(self, f))
            a.setflags(write=False)
            object.__setattr__(self, f, a)

    @property
    def n_modes(self) -> int:
        """Number of flexible modes."""
        return int(self.frequencies.shape[0])

    @property
    def mass(self) -> float:
        """Total mass, kg."""
        return float(self.nodal_mass.sum())

    def interface(self, name: str) -> tuple[int, ...]:
        """Node indices of the interface set ``name``."""
        for key, idx in self.interfaces:
            if key == name:
                return idx
        raise KeyError(f"no interface node set {name!r}; have {[k for k, _ in self.interfaces]}")

    def mode_matrix(self) -> np.ndarray:
        """Translational mode shapes as a (3N, n) matrix, DOF order x0, y0, z0, x1, ..."""
        return self.modes.reshape(-1, self.n_modes)

    def save(self, path: str | Path) -> None:
        """Write the basis atomically to ``path`` (.npz)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        names = [k for k, _ in self.interfaces]
        arrays = {f"iface_{i}": np.asarray(v, np.int64) for i, (_, v) in enumerate(self.interfaces)}
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp.npz")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, nodes=self.nodes, triangles=self.triangles,
                         nodal_mass=self.nodal_mass, modes=self.modes,
                         modal_mass=self.modal_mass, modal_stiffness=self.modal_stiffness,
                         frequencies=self.frequencies, damping=self.damping,
                         labels=np.array(self.labels, dtype=str),
                         iface_names=np.array(names, dtype=str), key=np.array(self.key),
                         **arrays)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    @classmethod
    def load(cls, path: str | Path) -> "ModalBasis":
        """Read a basis written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as d:
            names = [str(n) for n in d["iface_names"]]
            ifaces = tuple((n, tuple(int(i) for i in d[f"iface_{k}"])) for k, n in enumerate(names))
            return cls(d["nodes"], d["triangles"], d["nodal_mass"], d["modes"], d["modal_mass"],
                       d["modal_stiffness"], d["frequencies"], d["damping"],
                       tuple(str(s) for s in d["labels"]), ifaces, str(d["key"]))


def default_cache_dir() -> Path:
    """``$RAILRIDE_CACHE_DIR`` or ``~/.cache/railride``, plus ``modal``."""
    root = os.environ.get("RAILRIDE_CACHE_DIR") or os.path.join(
        os.path.expanduser("~"), ".cache", "railride")
    return Path(root) / "modal"


def cache_key(vehicle: object, mesh_size: float, n_modes: int) -> str:
    """Content hash of the inputs of :func:`modal_basis`."""
    payload = {
        "carbody": dataclasses.asdict(vehicle.carbody),  # type: ignore[attr-defined]
        "semi_base": vehicle.bogie.semi_base,  # type: ignore[attr-defined]
        "air_spring_semi_spacing": vehicle.secondary.air_spring_semi_spacing,  # type: ignore
        "mesh_size": float(mesh_size), "n_modes": int(n_modes),
        "algorithm": ALGORITHM_VERSION,
    }
    mesh = getattr(vehicle.carbody, "mesh", None)  # type: ignore[attr-defined]
    if mesh is not None:   # the user's FE file: its content, not only its name
        try:
            payload["mesh_sha256"] = hashlib.sha256(Path(mesh.file).read_bytes()).hexdigest()
        except OSError:
            payload["mesh_sha256"] = None
    text = json.dumps(payload, sort_keys=True, default=float)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def damping_ratios(frequencies: np.ndarray, labels: tuple[str, ...], zeta1: float) -> np.ndarray:
    """Structural damping ratio proportional to frequency, anchored at the first vertical
    bending mode (seed Eq. 4: ``zeta_i = mu I omega_i / (2 E I)``, i.e. ``zeta_1 f_i / f_1``).
    """
    try:
        f1 = frequencies[labels.index("1st vertical bending")]
    except ValueError:
        f1 = frequencies[0]
    return zeta1 * frequencies / f1


def mount_mode_labels(body: CarbodyModel, res: ModalResult) -> tuple[str, ...]:
    """Mode labels, with modes dominated by one mounted item named after it."""
    labels = list(res.labels)
    mass = body.model.nodal_mass()
    trans = res.translations()
    energy = mass[:, None] * np.einsum("nim,nim->nm", trans, trans)
    total = energy.sum(axis=0)
    for att in body.equipped.attachments:
        if att.rigid:
            continue
        share = energy[att.node] / total
        for k in np.flatnonzero(share >= MOUNT_MODE_SHARE):
            labels[k] = f"{att.item.name} on its mounts"
    return tuple(labels)


def basis_from_modes(body: CarbodyModel, res: ModalResult, zeta1: float, key: str = "",
                     n_modes: int | None = None) -> ModalBasis:
    """Build a :class:`ModalBasis` from the computed modes of ``body``.

    Damping: the structure's share of each mode's strain energy gets the ratio of
    :func:`damping_ratios`, each mount's share its own (:func:`buildup.modal_damping`).
    """
    n = res.frequencies.shape[0] if n_modes is None else n_modes
    shapes = res.shapes[:, :n]
    k, m = body.matrices()
    modal_mass = np.einsum("ij,ij->j", shapes, m @ shapes)
    modal_stiffness = np.einsum("ij,ij->j", shapes, k @ shapes)
    trans = shapes.reshape(-1, DOF_PER_NODE, n)[:, :3, :]
    freqs = res.frequencies[:n]
    labels = mount_mode_labels(body, res)[:n]
    structural = damping_ratios(freqs, tuple(res.labels[:n]), zeta1)
    zeta = modal_damping(body.equipped, shapes, modal_stiffness / modal_mass, structural)
    return ModalBasis(body.model.nodes, body.model.triangles, body.model.nodal_mass(), trans,
                      modal_mass, modal_stiffness, freqs, zeta, labels, body.interfaces, key)


def modal_basis(vehicle: object, n_modes: int = 30, mesh_size: float = DEFAULT_MESH_SIZE,
                cache_dir: str | Path | None = None, use_cache: bool = True) -> ModalBasis:
    """Modal basis of the vehicle's car body, from the cache when present.

    Parameters
    ----------
    vehicle : railride.vehicle.Vehicle
        Vehicle description.
    n_modes : int
        Number of flexible modes.
    mesh_size : float
        Element size, m.
    cache_dir : path, optional
        Cache directory (see module docstring for the default).
    use_cache : bool
        Read and write the cache.
    """
    key = cache_key(vehicle, mesh_size, n_modes)
    path = (Path(cache_dir) if cache_dir is not None else default_cache_dir()) / f"{key}.npz"
    if use_cache and path.exists():
        try:
            return ModalBasis.load(path)
        except (OSError, ValueError, KeyError):
            pass  # unreadable cache entry: recompute and overwrite
    body = build_carbody(vehicle, mesh_size)
    res = body.modes(n_modes=n_modes)
    zeta1 = vehicle.carbody.first_bending_damping  # type: ignore[attr-defined]
    basis = basis_from_modes(body, res, zeta1, key)
    if use_cache:
        basis.save(path)
    return basis
