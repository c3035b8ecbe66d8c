r"""
incline-slide
=============

A box sliding down a 30° incline with Coulomb friction μ = 0.3 (tan 30° = 0.577 > μ: it slides).

A box 0.4 x 0.3 x 0.2 m (mass 2 kg) placed at rest with its bottom face on a static plane through the origin with normal (sin 30°, 0, cos 30°), under gravity, restitution 0.5, friction 0.3. Closed form: it slides down the slope (towards +x) with a = g (sin θ − μ cos θ) = 2.35629 m/s², so it has gone ½ a t² = 4.71257 m at t = 2 s, without turning and without leaving the plane (the normal force m g cos θ = 16.99 N, the friction μ m g cos θ = 5.097 N). Look for: the acceleration to 1e-4 relative, the height above the plane constant to 1e-6 m, ω = 0, and no bounce (the restitution never acts).

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate incline-slide --out incline-slide.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("incline-slide")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["position", "speed"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.666667, 1.333333, 2.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-incline-slide.gif
#    :alt: incline-slide, animated
