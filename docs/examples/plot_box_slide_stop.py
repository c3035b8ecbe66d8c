r"""
box-slide-stop
==============

A box pushed along flat ground slides to a stop under Coulomb friction μ = 0.4.

A box 0.4 x 0.3 x 0.2 m (mass 2 kg) resting with its bottom face on the ground plane z = 0, launched at 2.6 m/s along (2.4, 1, 0)/2.6 without spin, under gravity, restitution 0.5, friction 0.4. Closed form: it decelerates at μ g = 3.924 m/s² in a straight line and stops at t = v₀/(μ g) = 0.662589 s after v₀²/(2 μ g) = 0.861366 m, then stays (static friction needs no force on flat ground). Look for: the distance to 1e-4 relative, the stop time, no turning off course, and no motion after the stop.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-slide-stop --out box-slide-stop.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-slide-stop")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["speed", "position"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.5, 1.0, 1.5])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-slide-stop.gif
#    :alt: box-slide-stop, animated
