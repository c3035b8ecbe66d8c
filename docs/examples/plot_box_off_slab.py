r"""
box-off-slab
============

A box slides along a slab, over its end and down onto the ground, where it comes to rest.

A cube 0.1 m on a side (mass 1 kg) sits flat on a static slab (a box 1 x 0.6 x 0.1 m centred at (0, 0, 0.05): top at z = 0.1, end at x = 0.5), its centre at (0.1, 0, 0.15), sliding toward the end at v₀ = 2 m/s; the ground is the plane z = 0; under gravity, restitution 0, friction 0.3; persistent contact at the acceleration level. Closed form while it slides on the slab: x = x₀ + v₀ t − ½ μ g t², exactly, as long as the centre of pressure of the slab's force is on the slab. Friction at the bottom face puts that centre μ h/2 = 0.015 m ahead of the box's centre, so it reaches the end when the centre is at x = 0.485 m, at t = 0.232153 s and v = 1.316773 m/s; from there the box tips over the end while it slides, falls, lands on the ground and comes to rest on a face (centre at z = 0.05 m, energy m g h/2 = 0.4905 J). The scene is symmetric under y → −y. Look for: the slide on the closed form, the energy never rising, no chatter of landings (the box lands on one edge, then falls flat) and the box at rest flat on the ground at the end, on its mirror plane.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-off-slab --out box-off-slab.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-off-slab")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "energy"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.266667, 0.533333, 0.8])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-off-slab.gif
#    :alt: box-off-slab, animated
