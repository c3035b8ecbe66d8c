r"""
cradle-touching
===============

Newton's cradle with the balls touching: what the simultaneous-impact law makes of it.

Five equal solid spheres (radius 0.05 m, 1 kg) touching in a row along x in free space (no gravity); the first moves at 1 m/s into the others; restitution 1, no friction. Real cradles send the last ball off at 1 m/s (the gaps' answer). One complementarity solve over all touching contacts sends several balls off together instead; the law here resolves an impact in rounds (the contacts that approach, then those the previous round left approaching) and so gives the cradle's answer: balls 1–4 at rest, ball 5 at 1 m/s, all at t = 0 (docs/contact.md). Look for: which balls move, and momentum and energy conserved.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate cradle-touching --out cradle-touching.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("cradle-touching")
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
# .. image:: /figures/gallery-cradle-touching.gif
#    :alt: cradle-touching, animated
