r"""
incline-yawed
=============

The 30° incline with μ = 0.3 of incline-slide, turned by 45° about the vertical axis: same motion.

A box 0.4 x 0.3 x 0.2 m (mass 2 kg) at rest on a static plane with normal (sin 30° cos 45°, sin 30° sin 45°, cos 30°), its faces turned with the plane, under gravity, restitution 0.5, friction 0.3. Closed form: Coulomb friction is isotropic (the cone \|f_t\| ≤ μ f_n is round), so the box slides straight down the slope, along (cos 45°, sin 45°, −tan 30°)/\|…\|, with a = g (sin θ − μ cos θ) = 2.35629 m/s², as on the unturned plane. Engines that replace the cone by a pyramid slide faster here (MuJoCo's default pyramidal cone: +31 %). Look for: the acceleration equal to incline-slide's to 1e-9 relative, and the path's direction straight down the slope.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate incline-yawed --out incline-yawed.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("incline-yawed")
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
# .. image:: /figures/gallery-incline-yawed.gif
#    :alt: incline-yawed, animated
