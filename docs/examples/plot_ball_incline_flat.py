r"""
ball-incline-flat
=================

A ball rolls without slipping down a 30° incline, lands on the flat ground at its foot and rolls on.

A solid ball (radius 0.1 m, mass 1 kg) released at rest on a static plane through the origin with normal (sin 30°, 0, cos 30°), its centre 0.5 m up the slope from the origin, above a static ground plane z = −0.2; under gravity, restitution 0, friction 0.5 (rolling needs μ ≥ (2/7) tan 30° = 0.165); persistent contact at the acceleration level. Closed form: it rolls down at a = (5/7) g sin θ = 3.503571 m/s² and touches the ground when its centre has come 0.873205 m, at t\* = 0.706021 s and v\* = 2.473595 m/s. That landing is plastic and sticks (the friction it needs, 2(1 − cos θ)/(7 sin θ) = 0.077 of the normal impulse, is inside the cone), so the angular momentum about the ground's contact point is kept: v' = v\* (5 cos θ + 2)/7 = 2.236882 m/s, and 0.7 m (v\*² − v'²) = 0.780523 J is lost; then it rolls on at v' with ω = v'/r. Look for: the landing at t\* to 1e-9 s, the centre within 1e-9 m of its exact path throughout, the speed on the flat to 1e-9 (relative), and the energy constant but for the landing.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate ball-incline-flat --out ball-incline-flat.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("ball-incline-flat")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["speed", "energy"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.333333, 0.666667, 1.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-ball-incline-flat.gif
#    :alt: ball-incline-flat, animated
