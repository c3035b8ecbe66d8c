r"""
box-corner-drop
===============

A box dropped corner first: one vertex–face impact, then it tumbles and bounces to rest.

A box 0.4 x 0.3 x 0.2 m (mass 2 kg) turned 30° about x and then 20° about y, dropped from rest with its lowest corner 0.5 m above the ground plane, under gravity, restitution 0.5, no friction. Closed form of the first impact: at t1 = 0.319275 s the corner (r = [0.1327, −0.0799, −0.2203] m from the centre of mass) hits at 3.13209 m/s; with w = 1/m + (r × n)ᵀ J⁻¹ (r × n) = 1.29971 1/kg it takes the impulse Δp = 1.5 × 3.13209 / w = 3.61477 N s and loses (1 − ε²) v²/(2w) = 2.83045 J of kinetic energy. Look for: that first impact, energy never rising between impacts (no friction, only gravity), and the box coming to rest on a face.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-corner-drop --out box-corner-drop.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-corner-drop")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "omega"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 1.0, 2.0, 3.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-corner-drop.gif
#    :alt: box-corner-drop, animated
