r"""
box-flat-drop
=============

A box landing exactly flat on its four bottom corners: it must not start to spin.

A box 0.4 x 0.3 x 0.2 m (mass 2 kg), axis-aligned, dropped from rest with its bottom 0.5 m above the ground plane, under gravity, restitution 0.5, no friction. Closed form: it lands at t1 = √(2·0.5/9.81) = 0.319275 s at 3.13209 m/s on all four bottom corners at once and leaves at 0.5 × 3.13209 = 1.56605 m/s with ω = 0 (by symmetry), then bounces straight up and down like a ball until it rests flat. Look for: \|ω\| staying at round-off after every impact (contacts resolved one after another spin the box: the first corner treated tips it), and v⁺ = −ε v⁻.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-flat-drop --out box-flat-drop.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-flat-drop")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "omega"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.666667, 1.333333, 2.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-flat-drop.gif
#    :alt: box-flat-drop, animated
