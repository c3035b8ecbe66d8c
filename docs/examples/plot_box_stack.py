r"""
box-stack
=========

Three boxes stacked on the ground stand still for 10 s, held by resting contact with friction.

Boxes of 0.6 x 0.5 x 0.2 m (3 kg), 0.4 x 0.35 x 0.2 m (2 kg) and 0.25 x 0.2 x 0.2 m (1 kg), axis-aligned, each centred on the one below, the lowest on the ground plane z = 0, all at rest, under gravity, restitution 0.5, friction 0.5. Closed form: nothing moves; each face-on-face contact carries the weight of everything above it (9.81 N under the top box, 29.43 N under the middle one, 58.86 N on the ground), shared by the four corners of the smaller face (how is not determined: four supports are statically indeterminate; the solver's minimum-norm share is the symmetric one), and friction is zero. Look for: the top box moving less than 1e-6 m in 10 s, no energy gained, and no contact events.

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate box-stack --out box-stack.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("box-stack")
# The first 2 s of the scene's 10 s: a stack at rest looks the same at 2 s as at 10 s.
traj = rb.simulate(scene, duration=2.0)

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["height", "speed"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.666667, 1.333333, 2.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-box-stack.gif
#    :alt: box-stack, animated
