r"""
box-resting
===========

A box resting on the ground for 10 s: it must not move (resting contact, no bounce, no sinking).

A box 0.4 x 0.3 x 0.2 m (mass 2 kg) placed at rest with its bottom face on the ground plane z = 0, under gravity, restitution 0.5, no friction. Closed form: nothing moves; the four bottom corners carry the weight m g = 19.62 N between them (how it is shared is not determined: four supports of a rigid body are statically indeterminate), and the energy stays m g · 0.1 m = 1.962 J above the plane. Look for: the centre moving less than 1e-9 m in 10 s, no energy gained, and no contact events.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-resting --out box-resting.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-resting")
# The first 2 s of the scene's 10 s: a box at rest looks the same at 2 s as at 10 s.
traj = rb.simulate(scene, duration=2.0)

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "speed"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.666667, 1.333333, 2.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-resting.gif
#    :alt: box-resting, animated
