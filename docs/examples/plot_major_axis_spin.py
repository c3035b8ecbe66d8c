r"""
major-axis-spin
===============

Stable free spin about the major axis: the tennis-racket box that never flips.

Torque-free box 0.1 x 0.4 x 0.8 m spun at 5 rad/s about x, its axis of largest moment (Ixx = m(b^2 + c^2)/12 = 0.0667 kg m^2), with a 0.01 rad/s perturbation about y and z. A spin about the major (or minor) principal axis is stable: the perturbation only oscillates, with angular frequency omega_x sqrt((Ixx - Iyy)(Ixx - Izz)/(Iyy Izz)) = 4.62 rad/s, and never grows. Look for: omega_y and omega_z stay of order 0.01 rad/s for the whole run (compare with tennis-racket), and L and the kinetic energy stay constant.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate major-axis-spin --out major-axis-spin.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("major-axis-spin")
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
# .. image:: /figures/gallery-major-axis-spin.gif
#    :alt: major-axis-spin, animated
