r"""
tumbling-projectile
===================

A box with a full inertia, tilted and spinning off-axis, thrown under gravity for 10 s.

A box 0.3 x 0.4 x 0.5 m of mass 1 kg with non-uniform density, so its body inertia is a full symmetric matrix (principal moments 0.0172, 0.0298, 0.0360 kg m^2, principal axes not along the edges). It is the spinning-projectile box, followed for 10 s (about 70 turns of its angular velocity) instead of 2, so that the engines' orientation errors separate clearly: 4th-order RK4 at dt = 1e-3 stays below 1e-9 rad, a first-order step drifts by about 0.1 rad at dt = 1e-4. It is thrown from 1 m height with v = (3, 0, 8) m/s under gravity, tilted, and tumbling at omega = (2, -3, 6) rad/s about no principal axis. Gravity acts at the centre of mass, so it exerts no torque: the COM follows x(t) = x0 + v0 t + g t^2/2 exactly (apex 4.26 m at t = 0.82 s; it falls freely through z = 0, nothing is there), while L stays constant in the world and the rotation is the general torque-free motion of an asymmetric body (closed form in Jacobi elliptic functions). Look for: the parabola to round-off (rk4 is exact on a quadratic), constant L and rotational energy, and total energy conserved.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate tumbling-projectile --out tumbling-projectile.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("tumbling-projectile")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "omega", "energy-error"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 3.333333, 6.666667, 10.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-tumbling-projectile.gif
#    :alt: tumbling-projectile, animated
