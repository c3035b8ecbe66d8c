r"""
cradle-gaps
===========

Newton's cradle with 1 mm gaps: the last ball leaves with the first ball's velocity.

Five equal solid spheres (radius 0.05 m, 1 kg) in a row along x in free space (no gravity), 1 mm apart; the first moves at 1 m/s towards the others; restitution 1, no friction. Closed form: four separate impacts of equal masses, each an exchange of velocities, at t = 1, 2, 3, 4 ms; afterwards balls 1–4 are at rest and ball 5 moves at 1 m/s. Momentum and energy are conserved. Look for: these velocities to 1e-9 and the impact times.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate cradle-gaps --out cradle-gaps.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("cradle-gaps")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["speed"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.166667, 0.333333, 0.5])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-cradle-gaps.gif
#    :alt: cradle-gaps, animated
