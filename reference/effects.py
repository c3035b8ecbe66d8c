"""The effects a scene may declare, and the forces and torques they produce ("berechne f und τ").

Each effect is a small object with a ``name``, a one-line ``explain`` for ``rigid simulate --explain``,
``force_torque(model, state) -> (f, τ)``, both (N, 3) in the world frame (N, N·m), and
``kick(model, state, h) -> State``: the exact flow of ṗ = f, L̇ = τ over h with the configuration (x, R) held
fixed, which splitting methods compose. The simulator builds its list of effects from the scene and calls
nothing else: an effect that is not declared is never computed.

Contact and friction are not forces here: they act through impulses in the collision stage.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

__all__ = ["Gravity", "Damping", "FORCE_EFFECTS"]


# model -> {g: (m g, 0)}: the weights of a model's bodies, kept while the model lives (a tenth of a free step
# of 1000 boxes was spent making the same m g again)
_WEIGHTS = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class Gravity:
    """Uniform gravity acting at the centre of mass:  f = m g,  τ = 0.

    g : (3,) m/s², world frame. Static bodies (inverse mass 0) feel no force.
    """

    g: np.ndarray
    name: str = "gravity"

    def __post_init__(self):
        object.__setattr__(self, "g", np.asarray(self.g, dtype=float))

    @property
    def explain(self):
        return f"gravity: f = m g with g = {np.asarray(self.g).tolist()} m/s² at each COM (no torque)"

    def force_torque(self, model, state):
        """f = m g, τ = 0: the same every step, so made once per model (read-only arrays)."""
        per_model = _WEIGHTS.setdefault(model, {})
        key = tuple(self.g.tolist())
        if key not in per_model:
            f = np.where(model.dynamic, model.m, 0.0)[:, None] * self.g  # f = m g
            tau = np.zeros_like(f)
            f.setflags(write=False)
            tau.setflags(write=False)
            per_model[key] = (f, tau)
        return per_model[key]

    def kick(self, model, state, h):
        """p ← p + h m g (exact: the force is constant)."""
        f, _ = self.force_torque(model, state)
        return state.replace(p=state.p + h * f)


@dataclass(frozen=True)
class Damping:
    """Linear drag on both momenta:  f = −c_lin p,  τ = −c_ang L  (rates in 1/s).

    Alone, it has the closed form p(t) = p₀ e^(−c_lin t), L(t) = L₀ e^(−c_ang t).
    """

    linear: float
    angular: float
    name: str = "damping"

    @property
    def explain(self):
        return f"damping: f = -{self.linear:g}/s · p, tau = -{self.angular:g}/s · L"

    def force_torque(self, model, state):
        return -self.linear * state.p, -self.angular * state.L

    def kick(self, model, state, h):
        """p ← p e^(−c_lin h),  L ← L e^(−c_ang h) (exact flow of ṗ = −c p, L̇ = −c L)."""
        return state.replace(p=state.p * np.exp(-self.linear * h), L=state.L * np.exp(-self.angular * h))


# The effects that are forces (as opposed to "contact" and "friction", which are impulses).
FORCE_EFFECTS = ("gravity", "damping")
