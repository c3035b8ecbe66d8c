r"""
spinning-projectile
===================

A tumbling box with a full inertia matrix thrown under gravity: parabola plus free rotation.

A box 0.3 x 0.4 x 0.5 m of mass 1 kg with non-uniform density, so its body inertia is a full symmetric matrix (principal moments 0.0172, 0.0298, 0.0360 kg m^2, principal axes not along the edges). It is thrown from 1 m height with v = (3, 0, 8) m/s under gravity, tilted, and tumbling at omega = (2, -3, 6) rad/s about no principal axis. Gravity acts at the centre of mass, so it exerts no torque: the COM follows x(t) = x0 + v0 t + g t^2/2 exactly (apex 4.26 m at t = 0.82 s), while L stays constant in the world and the rotation is the general torque-free motion of an asymmetric body (closed form in Jacobi elliptic functions). Look for: the parabola to round-off (rk4 is exact on a quadratic), constant L and rotational energy, and total energy conserved.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate spinning-projectile --out spinning-projectile.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("spinning-projectile")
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
# .. image:: /figures/gallery-spinning-projectile.gif
#    :alt: spinning-projectile, animated
