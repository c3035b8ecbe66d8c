"""The state vector s = (x, R, p, L) of the lecture ("Der Zustandsvektor"), for N bodies at once.

    x : (N, 3)     centre of mass, world frame, m
    R : (N, 3, 3)  rotation body → world; its columns are the body axes in world coordinates
    p : (N, 3)     linear momentum, world frame, kg m/s
    L : (N, 3)     angular momentum about the COM, world frame, kg m²/s

The state is immutable; everything else is derived from it and the constant ``Model`` when asked for,
never cached:

    v = p / m,   J = R J0 Rᵀ,   J⁻¹ = R J0⁻¹ Rᵀ,   ω = J⁻¹ L,   T = ½ p·v + ½ L·ω
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .algebra import mat_T_vec, mat_vec

__all__ = ["State", "inertia_world", "inverse_inertia_world", "kinetic_energy"]


def inertia_world(R, J0):
    """J = R J0 Rᵀ: the inertia tensor in world coordinates. (..., 3, 3)"""
    return R @ J0 @ np.swapaxes(R, -1, -2)


def inverse_inertia_world(R, J0_inv):
    """J⁻¹ = R J0⁻¹ Rᵀ (valid because R⁻¹ = Rᵀ for a rotation). (..., 3, 3)"""
    return R @ J0_inv @ np.swapaxes(R, -1, -2)


def kinetic_energy(model, state):
    """T = ½ p·v + ½ L·ω per body, J. (N,) — 0 for a static body."""
    return 0.5 * np.einsum("ni,ni->n", state.p, state.v(model)) + 0.5 * np.einsum(
        "ni,ni->n", state.L, state.omega(model)
    )


@dataclass(frozen=True, eq=False)
class State:
    """s = (x, R, p, L) for N bodies; arrays are read-only. See the module docstring for shapes and units."""

    x: np.ndarray
    R: np.ndarray
    p: np.ndarray
    L: np.ndarray

    def __post_init__(self):
        for name in ("x", "R", "p", "L"):
            arr = np.array(getattr(self, name), dtype=float)  # a private copy: nobody else can mutate it
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def subset(self, idx):
        """The state of the bodies idx (M,) (indices, in that order, or an (N,) bool mask): rows idx of x, R,
        p, L; with ``Model.subset(idx)`` the same bodies as a system of their own."""
        return State(x=self.x[idx], R=self.R[idx], p=self.p[idx], L=self.L[idx])

    def replace(self, **changes):
        """A new state with some of x, R, p, L replaced."""
        fields = {"x": self.x, "R": self.R, "p": self.p, "L": self.L}
        fields.update(changes)
        return State(**fields)

    # --- derived quantities -------------------------------------------------------------------
    def v(self, model):
        """v = p/m: COM velocity, world frame, m/s. (N, 3)"""
        return model.inv_m[:, None] * self.p

    def J_inv(self, model):
        """J⁻¹ = R J0⁻¹ Rᵀ: inverse world inertia, 1/(kg m²). (N, 3, 3)"""
        return inverse_inertia_world(self.R, model.J0_inv)

    def J(self, model):
        """J = R J0 Rᵀ: world inertia, kg m². (N, 3, 3)"""
        return inertia_world(self.R, model.J0)

    def omega(self, model):
        """ω = J⁻¹ L = R (J0⁻¹ (Rᵀ L)): angular velocity, world frame, rad/s. (N, 3)

        Read right to left: L in the body frame, the body's inverse inertia, back to the world — three
        matrix–vector products, cheaper than forming J⁻¹ (two matrix products) and the same number.
        """
        return mat_vec(self.R, model.body_rate(mat_T_vec(self.R, self.L)))

    def energy(self, model):
        """Kinetic energy per body, J. (N,)"""
        return kinetic_energy(model, self)
