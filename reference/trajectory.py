"""The recorded motion: the state of every body at every output time, and how it was made.

    t : (T,)          s
    x : (T, N, 3)     COM, world, m
    R : (T, N, 3, 3)  body → world
    p : (T, N, 3)     linear momentum, world, kg m/s
    L : (T, N, 3)     angular momentum about the COM, world, kg m²/s

Saved as ``.npz`` (contract): arrays t, x, R, p, L, names and meta (a JSON string: scene, engine and its
version, integrator, dt, package versions). ``m`` and ``J0`` are saved too when known, so that energies
can be recomputed from the file alone.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Trajectory", "Event"]


@dataclass(frozen=True)
class Event:
    """One contact of an impact (or a landing that becomes resting contact) found during the run.

    time           : s
    bodies         : (name of A, name of B); the normal points from B to A
    kind           : contact kind: "vertex-face", "edge-edge", "sphere-plane", …
    impulse        : Δp, the normal impulse A received, N s (≥ 0; B received −Δp n)
    classification : "colliding" | "resting" | "separating", by v_rel⁻ and the resting speed; or "stick":
                     a sliding contact came to rest (friction; impulse 0, point the material point of A)
    point          : (3,) contact point, world, m
    normal         : (3,) unit normal from B to A, world
    v_rel_before   : v_rel⁻ = n·(ẋa − ẋb) before, m/s
    v_rel_after    : v_rel⁺ after, m/s
    """

    time: float
    bodies: tuple
    kind: str
    impulse: float
    classification: str = ""
    point: tuple = ()
    normal: tuple = ()
    v_rel_before: float = float("nan")
    v_rel_after: float = float("nan")


# The arrays of ``Trajectory.carried`` are stored in the .npz under this prefix, beside t, x, R, p, L.
CARRIED_PREFIX = "carried_"


@dataclass(frozen=True, eq=False)
class Trajectory:
    t: np.ndarray
    x: np.ndarray
    R: np.ndarray
    p: np.ndarray
    L: np.ndarray
    names: tuple
    events: tuple = ()
    meta: dict = field(default_factory=dict)
    m: np.ndarray | None = None  # (N,) kg, inf for static bodies
    J0: np.ndarray | None = None  # (N, 3, 3) body inertia, kg m²
    # What the run's last step carried to the next, as named arrays (a reference run: the steps taken and,
    # with contact, ``collision.world.ContactMemory.to_arrays``), so that ``simulate(..., resume=traj)``
    # continues it bit for bit; None for engines and for files written before it existed.
    carried: dict | None = None

    @classmethod
    def from_states(cls, t, states, names, model=None, events=(), meta=None):
        """Stack a list of States (one per time) into arrays."""
        return cls(
            t=np.asarray(t, dtype=float),
            x=np.stack([s.x for s in states]),
            R=np.stack([s.R for s in states]),
            p=np.stack([s.p for s in states]),
            L=np.stack([s.L for s in states]),
            names=tuple(names),
            events=tuple(events),
            meta=dict(meta or {}),
            m=None if model is None else np.asarray(model.m),
            J0=None if model is None else np.asarray(model.J0),
        )

    # --- derived -------------------------------------------------------------------------------
    def omega(self):
        """ω = R J0⁻¹ Rᵀ L, world, rad/s: (T, N, 3). Needs J0 (0 for static bodies)."""
        J0_inv = _safe_inverse(self.J0)
        Jinv = self.R @ J0_inv[None] @ np.swapaxes(self.R, -1, -2)
        return np.einsum("tnij,tnj->tni", Jinv, self.L)

    def body_omega(self):
        """ω in the body frame, Rᵀ ω: (T, N, 3)."""
        return np.einsum("tnji,tnj->tni", self.R, self.omega())

    def kinetic_energy(self):
        """T = ½ p·p/m + ½ L·ω per body, J: (T, N)."""
        inv_m = np.where(np.isfinite(self.m), 1.0 / self.m, 0.0)
        return 0.5 * inv_m[None] * np.einsum("tni,tni->tn", self.p, self.p) + 0.5 * np.einsum(
            "tni,tni->tn", self.L, self.omega()
        )

    def mechanical_energy(self, gravity=None):
        """E = T + V per sample, J: (T,). V = −Σ m g·x over the moving bodies (uniform gravity g, m/s²; none: V = 0)."""
        E = self.kinetic_energy().sum(axis=1)
        if gravity is None:
            return E
        m = np.where(np.isfinite(self.m), self.m, 0.0)
        return E - np.einsum("n,tni,i->t", m, self.x, np.asarray(gravity, dtype=float))

    def index(self, name):
        """Position of body ``name`` in the arrays."""
        return self.names.index(name)

    # --- files ---------------------------------------------------------------------------------
    def save(self, path):
        """Write the .npz atomically: a temporary file in the same folder, then renamed over ``path``."""
        arrays = dict(t=self.t, x=self.x, R=self.R, p=self.p, L=self.L, names=np.array(self.names, dtype=str))
        meta = dict(self.meta)
        meta["events"] = [e.__dict__ for e in self.events]
        arrays["meta"] = np.array(json.dumps(meta, sort_keys=True, default=jsonable))
        if self.m is not None:
            arrays["m"] = self.m
        if self.J0 is not None:
            arrays["J0"] = self.J0
        for key, value in (self.carried or {}).items():
            arrays[CARRIED_PREFIX + key] = np.asarray(value)
        _write_atomic(path, "wb", lambda fh: np.savez(fh, **arrays))

    @classmethod
    def load(cls, path):
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            events = tuple(_event_from_dict(e) for e in meta.pop("events", []))
            return cls(
                t=data["t"], x=data["x"], R=data["R"], p=data["p"], L=data["L"],
                names=tuple(str(n) for n in data["names"]), events=events, meta=meta,
                m=data["m"] if "m" in data else None, J0=data["J0"] if "J0" in data else None,
                carried={k[len(CARRIED_PREFIX):]: data[k] for k in data.files if k.startswith(CARRIED_PREFIX)} or None,
            )


def _event_from_dict(e):
    fields = dict(e)
    for key in ("bodies", "point", "normal"):
        if key in fields:
            fields[key] = tuple(fields[key])
    return Event(**fields)


def write_text_atomic(path, text):
    """Write ``text`` to ``path`` whole or not at all."""
    _write_atomic(path, "w", lambda fh: fh.write(text))


def _write_atomic(path, mode, write):
    """Call write(file) on a temporary file in the target's folder, then rename it over ``path``.

    A reader never sees a half-written file, and a failure leaves nothing behind.
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".partial", dir=folder)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8"})) as fh:
            write(fh)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private; give it the usual permissions
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _safe_inverse(J0):
    out = np.zeros_like(J0)
    for i, J in enumerate(J0):
        if np.any(J):
            out[i] = np.linalg.inv(J)
    return out


def jsonable(value):
    """JSON form of numpy arrays and scalars (for ``json.dumps(default=...)``)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
