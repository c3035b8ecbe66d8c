r"""
tennis-racket
=============

Dzhanibekov flip: a free spin about the intermediate axis turns over every 4.4 s.

Torque-free box 0.1 x 0.4 x 0.8 m (principal moments Ixx > Iyy > Izz) spun at 5 rad/s about its intermediate axis y, with a 0.01 rad/s perturbation about x and z. The perturbation grows like exp(3.64 t) until the body turns over: omega_y changes sign at about 1.9 s and then every 4.36 s (the Dzhanibekov or tennis-racket flip). Look for: L and the kinetic energy stay constant through every flip (no torque acts), the flip times, and how the timing drifts between integrators: the motion runs close to the separatrix, so tiny errors shift the flips (it is ill-conditioned).

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate tennis-racket --out tennis-racket.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("tennis-racket")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["omega", "L"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 1.0, 2.0, 3.0, 4.0])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-tennis-racket.gif
#    :alt: tennis-racket, animated
