r"""
bullet-wall
===========

A 1 cm sphere at 100 m/s against a 1 cm thick wall at dt = 1e-2 s: it must bounce, never tunnel.

A solid sphere of diameter 1 cm (radius 0.005 m, 5 g) flies along x at 100 m/s towards a static box 1 cm thick (0.01 x 0.5 x 0.5 m) whose near face is 0.5 m ahead; no gravity, restitution 0.5. At dt = 1e-2 s the sphere moves 1 m per step, 50 times the wall's thickness plus its own size, so a step-end overlap test never sees them overlap. Closed form: it hits at t = 0.005 s and returns at 50 m/s. Look for: the impact at 5 ms and the sphere staying on the near side.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate bullet-wall --out bullet-wall.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("bullet-wall")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["position"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.016667, 0.033333, 0.05])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-bullet-wall.gif
#    :alt: bullet-wall, animated
