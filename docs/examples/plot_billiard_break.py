r"""
billiard-break
==============

A break of 10 billiard balls resting on a table (ε = 0.9): horizontal momentum is conserved.

A cue ball (radius 28.575 mm, 0.17 kg) rolls — slides, as there is no friction — at 5 m/s along x into a triangle of ten touching equal balls, all resting on the static table plane z = 0 under gravity; restitution 0.9 for every pair, no friction. Every ball's centre is at the same height, so every ball–ball normal is horizontal and the table only carries the weight: the total horizontal momentum (0.85 kg m/s along x) is conserved through the break, the kinetic energy never increases, and no ball leaves the table or sinks into it. Look for: these, and how the impact law spreads the rack (simultaneous contacts, resolved in rounds).

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate billiard-break --out billiard-break.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("billiard-break")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["speed", "position"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.333333, 0.666667, 1.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-billiard-break.gif
#    :alt: billiard-break, animated
