r"""
symmetric-top
=============

Torque-free precession of an axially symmetric body (closed form).

Torque-free box 0.2 x 0.2 x 0.6 m of mass 1 kg: axially symmetric about its body z axis, I1 = I2 = 1/30 kg m^2, I3 = 1/150 kg m^2. It starts tilted by 30 degrees about x and spins at 10 rad/s about its symmetry axis with 1 rad/s across it (body frame omega = (1, 0, 10) rad/s). Closed form: in the body frame, omega_3 is constant and (omega_1, omega_2) turns about the axis at Omega = omega_3 (I1 - I3)/I1 = 8 rad/s; in the world, L is fixed and the symmetry axis sweeps a cone of half-angle atan(1/2) = 26.57 degrees about L at the rate \|L\|/I1 = sqrt(5) rad/s. Look for: the precession rate and cone angle, and that L and the kinetic energy stay constant.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate symmetric-top --out symmetric-top.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("symmetric-top")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["omega", "L"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 3.333333, 6.666667, 10.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-symmetric-top.gif
#    :alt: symmetric-top, animated
