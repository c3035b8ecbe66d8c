r"""
boxes-edge-on-edge
==================

Two boxes collide edge on edge in free space (no gravity): total p and L are conserved.

Box "upper" (1.0 x 0.2 x 0.2 m, 1 kg) is turned 45° about x, so that an edge along x points down; box "lower" (0.2 x 1.0 x 0.2 m, 2 kg) is turned 45° about y, so that an edge along y points up. The edges cross at right angles, 0.2 m from the upper box's centre along its edge, so the impact also spins it. Upper moves down at 1 m/s, lower up at 0.5 m/s; restitution 0.7, no friction. Closed form: the edges meet at t = (1 − 0.2√2)/1.5 = 0.478105 s with v_rel⁻ = −1.5 m/s along n = ea × eb = z (normalised and oriented from lower to upper); an edge–edge contact, a single impact. Total linear momentum (here 0) and angular momentum about any fixed point are conserved, and the kinetic energy drops by exactly (1 − ε²) (v_rel⁻)² / (2 (wa + wb)). Look for: the contact kind and normal, and these conservation laws to round-off.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate boxes-edge-on-edge --out boxes-edge-on-edge.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("boxes-edge-on-edge")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["omega", "L"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.266667, 0.533333, 0.8])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-boxes-edge-on-edge.gif
#    :alt: boxes-edge-on-edge, animated
