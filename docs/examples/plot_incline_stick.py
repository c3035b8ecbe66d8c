r"""
incline-stick
=============

A box held on a 30° incline by Coulomb friction μ = 0.7 (tan 30° = 0.577 < μ: it sticks).

A box 0.4 x 0.3 x 0.2 m (mass 2 kg) placed at rest with its bottom face on a static plane through the origin with normal (sin 30°, 0, cos 30°), under gravity, restitution 0.5, friction 0.7. Closed form: nothing moves; friction carries the slope's pull m g sin θ = 9.81 N, inside the cone μ m g cos θ = 11.89 N. Look for: the box moving less than 1e-6 m in 2 s, no energy change, and no contact events.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate incline-stick --out incline-stick.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("incline-stick")
# The first 0.5 s of the scene's 2 s: a box that sticks looks the same at 0.5 s as at 2 s.
traj = rb.simulate(scene, duration=0.5)

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["position", "speed"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.166667, 0.333333, 0.5])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-incline-stick.gif
#    :alt: incline-stick, animated
