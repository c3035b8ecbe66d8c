"""The system (model and declared effects) and its subsets: ``System.subset`` keeps the bodies asked for,
subsets the effects that hold per-body arrays and keeps the others, so collision code never rebuilds one."""

from dataclasses import dataclass

import numpy as np

from reference.bodies import Model
from reference.dynamics import System
from reference.effects import Damping, Gravity
from reference.state import State


@dataclass(frozen=True)
class _PerBodyForce:
    """A constant force f (N, 3) on each body, with a subset method: what a contact wrench is."""

    f: np.ndarray
    name: str = "per-body force"

    def force_torque(self, model, state):
        return self.f, np.zeros_like(self.f)

    def subset(self, idx):
        return _PerBodyForce(self.f[idx])


def test_system_subset_takes_the_models_rows_and_each_effects_subset():
    model = Model.from_bodies(["a", "b", "c"], [1.0, 2.0, 3.0], [np.eye(3), 2.0 * np.eye(3), 3.0 * np.eye(3)])
    gravity, damping = Gravity([0.0, 0.0, -9.81]), Damping(0.1, 0.2)
    per_body = _PerBodyForce(np.arange(9.0).reshape(3, 3))
    system = System(model, (gravity, per_body, damping))
    idx = [2, 0]
    sub = system.subset(idx)
    assert sub.model.names == ("c", "a")
    np.testing.assert_array_equal(sub.model.m, model.m[idx])
    assert sub.effects[0] is gravity and sub.effects[2] is damping  # the same law for every body: kept
    np.testing.assert_array_equal(sub.effects[1].f, per_body.f[idx])  # per-body arrays: its own subset
    # the subset's forces on its bodies are the full system's on those bodies
    state = State(x=np.zeros((3, 3)), R=np.tile(np.eye(3), (3, 1, 1)), p=np.ones((3, 3)), L=np.ones((3, 3)))
    f, tau = system.force_torque(state)
    f_sub, tau_sub = sub.force_torque(state.subset(idx))
    np.testing.assert_array_equal(f_sub, f[idx])
    np.testing.assert_array_equal(tau_sub, tau[idx])
