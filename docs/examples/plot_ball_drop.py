r"""
ball-drop
=========

A ball bouncing on the ground plane with restitution 0.8 (an example with contact).

A solid sphere (radius 0.1 m, mass 1 kg) dropped from rest with its centre 1 m above a static ground plane z = 0, under gravity, with restitution 0.8 and no friction. It first hits at t = 0.428 s at 4.20 m/s; each bounce returns it with 0.8 times the speed, so each apex of the centre is 0.1 m + 0.64^k 0.9 m and each flight lasts 0.8 times the one before: the bounces accumulate at t = 0.428 (1 + 2 (0.8/0.2)) = 3.86 s, after which the ball must rest on the plane without sinking or jittering. Look for: the impact times and apex heights, momentum along x and y staying zero, and a clean transition from bouncing to resting contact.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate ball-drop --out ball-drop.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("ball-drop")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "energy"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 1.666667, 3.333333, 5.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-ball-drop.gif
#    :alt: ball-drop, animated
