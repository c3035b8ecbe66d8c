r"""
box-rocking
===========

A tall box released tilted 10° on its edge rocks from edge to edge, losing energy at each landing.

A box 0.2 x 0.3 x 0.6 m (mass 1 kg) stands on the plane z = 0 on its bottom edge x = 0.1, tilted 10° about y, at rest, under gravity, restitution 0, friction 1; persistent contact at the acceleration level. Its centre is inside its base (10° < α = atan(w/h) = 18.435°), so it falls back, lands on the other edge, and rocks. Closed form (Housner 1963): between landings the box is a pendulum about one edge (energy conserved); each landing is a plastic impact at the new edge only (the old one lifts off), which keeps the angular momentum about the new edge, so ω⁺ = r ω⁻ with r = 1 − (3/2) sin²α = 0.85, and the energy above that of the box at rest (m g h/2 = 2.943 J) falls by r² = 0.7225 per landing. Landings at t = 0.294775 and 0.706264 s (independent one-degree-of-freedom solves, validation.persistent), the mechanical energy 3.068638 J before, 3.033774 J after the first, 3.008584 J after the second. Look for: the energy constant between landings and falling by the closed form's step at each, never rising, and the landings at their times.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-rocking --out box-rocking.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-rocking")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["omega", "energy"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.333333, 0.666667, 1.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-rocking.gif
#    :alt: box-rocking, animated
