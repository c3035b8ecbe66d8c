"""The equations of motion ("Die Bewegungsgleichungen"):

    ṡ = d/dt (x, R, p, L) = (p/m,  [ω]× R,  f,  τ)   with  ω = J⁻¹ L,  J⁻¹ = R J0⁻¹ Rᵀ

``System`` pairs the constant model with the declared effects; it is what an integrator advances.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .algebra import skew

__all__ = ["StateDerivative", "derivative", "System"]


class StateDerivative(NamedTuple):
    """ṡ = (ẋ, Ṙ, ṗ, L̇), shapes (N, 3), (N, 3, 3), (N, 3), (N, 3)."""

    xdot: np.ndarray
    Rdot: np.ndarray
    pdot: np.ndarray
    Ldot: np.ndarray


def derivative(model, state, force, torque):
    """ṡ = (p/m, (J⁻¹L)× R, f, τ) for given total force f and torque τ, both (N, 3), world frame."""
    omega = state.omega(model)  # ω = J⁻¹ L = R J0⁻¹ Rᵀ L
    return StateDerivative(
        xdot=state.v(model),  # ẋ = p/m
        Rdot=skew(omega) @ state.R,  # Ṙ = [ω]× R
        pdot=np.asarray(force, dtype=float),  # ṗ = f
        Ldot=np.asarray(torque, dtype=float),  # L̇ = τ
    )


@dataclass(frozen=True, eq=False)
class System:
    """The constant model and the force effects the scene declared (a tuple, possibly empty)."""

    model: object
    effects: tuple = ()

    def force_torque(self, state):
        """f = Σ f_effect, τ = Σ τ_effect over the declared effects only. (N, 3) each."""
        if not self.effects:
            return np.zeros((self.model.n, 3)), np.zeros((self.model.n, 3))
        f, tau = self.effects[0].force_torque(self.model, state)
        for effect in self.effects[1:]:
            fe, te = effect.force_torque(self.model, state)
            f = f + fe
            tau = tau + te
        return f, tau

    def subset(self, idx):
        """The system of the bodies idx (M,) alone (indices, in that order, or an (N,) bool mask):
        ``Model.subset(idx)``, and each effect's ``subset(idx)`` where it has one (an effect that holds
        per-body arrays, such as a contact wrench); an effect without one (gravity, damping: the same law for
        every body) is kept as it is."""
        effects = tuple(e.subset(idx) if hasattr(e, "subset") else e for e in self.effects)
        return System(self.model.subset(idx), effects)

    def derivative(self, state):
        """ṡ at ``state`` with the forces of the declared effects."""
        return derivative(self.model, state, *self.force_torque(state))

    def kick(self, state, h, reverse=False):
        """Each effect's exact momentum flow over h in turn (in reverse order if ``reverse``), R and x fixed.

        Composing kick(h/2), a drift, and kick(h/2, reverse=True) is symmetric, hence second order.
        """
        for effect in reversed(self.effects) if reverse else self.effects:
            state = effect.kick(self.model, state, h)
        return state
