r"""
ball-over-edge
==============

A frictionless ball slides round a block's sharp top edge and flies off where the edge lets it go.

A ball (radius 0.1 m, mass 0.5 kg) touches the top edge x = 0.5, z = 1 of a static block 1 x 1 x 1 m (centred at (0, 0, 0.5)), its centre 0.05 rad past the top of the circle about the edge, moving along that circle at v₀ = 0.3 m/s, under gravity, restitution 0, no friction; persistent contact at the acceleration level. Closed form: on the circle, energy gives v² = v₀² + 2 g r (cos θ₀ − cos θ), and the normal force m g cos θ − m v²/r vanishes at cos θ\* = (v₀²/(g r) + 2 cos θ₀)/3, θ\* = 0.800407 rad (45.86°), reached at t\* = 0.156845 s (the quadrature of r dθ/v); from there the centre follows the parabola from that point and velocity. No friction, no impact: the energy is conserved. Look for: the lift-off event at t\* to 1e-9 (relative), the centre within 1e-8 m of the circle and then the parabola, and the energy constant to 1e-9 (relative).

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate ball-over-edge --out ball-over-edge.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("ball-over-edge")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["position", "energy-error"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.133333, 0.266667, 0.4])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-ball-over-edge.gif
#    :alt: ball-over-edge, animated
