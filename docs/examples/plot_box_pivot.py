r"""
box-pivot
=========

A tall box released tilted 30° on its bottom edge pivots about it on rough ground, then slips.

A box 0.2 x 0.3 x 0.6 m (mass 1 kg) stands on the plane z = 0 on its bottom edge x = 0.1, tilted 30° about y (its top toward +x), at rest, under gravity, restitution 0, friction 1; persistent contact at the acceleration level (the contact force solved from the state in every integrator stage). While friction holds the edge the box is a pendulum about it: I_e θ̈ = m g d sin(θ − α), I_e = m (w² + h²)/3 = 0.133333 kg m², d = ½ √(w² + h²) = 0.316228 m, α = atan(w/h) = 18.435°, with no impact and no slip, so the energy is conserved; the tilt at 0.4 s is 1.021350 rad (58.52°, an independent one-degree-of-freedom solve, validation.persistent). The ground force needed passes \|f_t\| = μ f_n at t = 0.469862 s (73°): from there the edge slides (at the velocity level), the box lands on its side and comes to rest. Look for: the tilt against the pendulum's to 1e-8 rad and the energy constant to 1e-9 (relative) until the slip event, the slip at its time, and the energy never rising after it.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-pivot --out box-pivot.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-pivot")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "energy"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.2, 0.4, 0.6])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-pivot.gif
#    :alt: box-pivot, animated
