r"""
sphere-roll
===========

A solid ball launched sliding without spin on flat ground: it slides, spins up, and then rolls.

A solid sphere (radius 0.1 m, mass 1 kg) resting on the ground plane z = 0, launched at v₀ = 3 m/s along x with ω = 0, under gravity, restitution 0.5, friction 0.2. Closed form: while it slides, v = v₀ − μ g t and ω r = (5/2) μ g t; the slip v − ω r vanishes at t = 2 v₀/(7 μ g) = 0.436872 s, after 1.12339 m, and from then on it rolls at 5 v₀/7 = 2.142857 m/s with ω = v/r, and friction is zero (the angular momentum about the contact point, m v₀ r, is conserved throughout). Look for: the start of rolling (a "stick" event) to 1e-4 relative, the rolling speed to 1e-6, and the energy lost, m v₀²/7 = 1.28571 J.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate sphere-roll --out sphere-roll.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("sphere-roll")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["speed", "omega"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.333333, 0.666667, 1.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-sphere-roll.gif
#    :alt: sphere-roll, animated
