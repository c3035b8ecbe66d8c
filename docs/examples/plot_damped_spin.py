r"""
damped-spin
===========

A moving, spinning sphere under linear and angular damping: exponential decay (closed form).

A solid sphere (radius 0.1 m, mass 1 kg) moving at v = (2, 0, 1) m/s and spinning at omega = (1, 2, 10) rad/s, with only the "damping" effect: dp/dt = -c p with c = 0.5 1/s and dL/dt = -k L with k = 0.3 1/s, no gravity. Closed form: p(t) = p0 exp(-c t), so x(t) = x0 + v0 (1 - exp(-c t))/c (it coasts towards x0 + v0/c = (4, 0, 2) m), and L(t) = L0 exp(-k t); a sphere's omega keeps its direction and decays at the same rate. Look for: the exponential decay rates, the final position, and kinetic energy falling as exp(-2 c t) and exp(-2 k t).

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate damped-spin --out damped-spin.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("damped-spin")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["speed", "omega"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 3.333333, 6.666667, 10.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-damped-spin.gif
#    :alt: damped-spin, animated
