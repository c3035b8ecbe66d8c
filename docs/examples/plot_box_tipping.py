r"""
box-tipping
===========

A box overhanging a table edge tips over it, pivoting while friction holds the edge, then falls.

A box 0.4 x 0.3 x 0.2 m (mass 2 kg) rests on a static table (a box 1 x 1 x 0.8 m centred at (0, 0, 0.4), top at z = 0.8, edge at x = 0.5) with its centre 0.05 m beyond the edge, at rest, under gravity, restitution 0, friction 0.8; the floor is the plane z = 0. Closed form while it pivots: the box turns about the edge, its centre on a circle of radius ρ = √(0.05² + 0.1²) = 0.111803 m about it, with ½ I_e θ̇² = m g ρ (cos φ₀ − cos(φ₀ + θ)), φ₀ = atan(0.05/0.1), I_e = m (0.4² + 0.2²)/12 + m ρ² = 0.0583333 kg m²; it pivots until friction cannot hold the edge (\|f_t\| = μ f_n) or the edge force vanishes, then slides off and falls to the floor. Look for: θ̇(θ) on the energy curve and the centre on the circle during the pivot, and the energy never rising.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-tipping --out box-tipping.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-tipping")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "omega"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.266667, 0.533333, 0.8])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-tipping.gif
#    :alt: box-tipping, animated
