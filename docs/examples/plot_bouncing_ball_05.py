r"""
bouncing-ball-05
================

A ball bouncing on the ground with restitution 0.5: apexes h0 ε^(2k), rest at t∞ = 1.285059 s.

A solid sphere (radius 0.1 m, mass 1 kg) dropped from rest with its centre 1 m above a static ground plane z = 0 (its bottom h0 = 0.9 m above it), under gravity g = 9.81 m/s², restitution ε = 0.5, no friction. Closed form: first impact at t1 = √(2 h0/g) = 0.428353 s at 4.20214 m/s; bounce k leaves with ε^k times that speed, its apex is 0.1 + 0.9 ε^(2k) m (k = 1..4: 0.325, 0.15625, 0.114063, 0.103516 m), it lasts 2 ε^k t1, and the bounces accumulate at t∞ = t1 (1 + 2ε/(1 − ε)) = 1.285059 s, after which the ball rests on the plane. Look for: the impact times and apexes against these values, horizontal momentum staying zero, and a clean end in resting contact (no jitter, no sinking).

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate bouncing-ball-05 --out bouncing-ball-05.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("bouncing-ball-05")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "energy"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 1.0, 2.0, 3.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-bouncing-ball-05.gif
#    :alt: bouncing-ball-05, animated
