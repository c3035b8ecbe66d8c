r"""
elastic-ball
============

A perfectly elastic ball (ε = 1) bouncing 200 times: every apex is the drop height.

A solid sphere (radius 0.1 m, mass 1 kg) dropped from rest with its centre 1 m above the ground plane z = 0, under gravity, restitution 1, no friction. Closed form: impacts at t1 (2k + 1) with t1 = √(2·0.9/9.81) = 0.428353 s (the 200th at 170.9128 s), each at 4.20214 m/s, and every apex is the centre at 1 m. Look for: the apex staying at 1 m to 1e-6 over the 200 bounces (a method that resolves the impact at the end of a step, already inside the plane, gains height; engines creep), and the mechanical energy staying constant.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate elastic-ball --out elastic-ball.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("elastic-ball")
# The first 10 s of the scene's 171.5 s: its first bounces show what all 200 do; rigid stability runs every one of them.
traj = rb.simulate(scene, duration=10.0)

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "energy-error"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 3.333333, 6.666667, 10.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-elastic-ball.gif
#    :alt: elastic-ball, animated
