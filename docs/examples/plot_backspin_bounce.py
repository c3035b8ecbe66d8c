r"""
backspin-bounce
===============

A ball thrown forward with strong backspin bounces back towards the thrower.

A solid sphere (radius 0.1 m, mass 1 kg, I = 2/5 m r²) with its bottom 0.458716 m above the ground plane z = 0, moving at 1 m/s along x with backspin ω = (0, −80, 0) rad/s, under gravity, restitution 0.5, friction 0.4. Closed form: it lands at t₁ = 0.305810 s at V = 3 m/s; its contact point slips forwards at 1 + 80·0.1 = 9 m/s and keeps slipping through the whole impact (9 > (7/2) μ (1 + ε) V = 6.3 m/s), so the impulse is (1 + ε) m V = 4.5 N s up and μ (1 + ε) m V = 1.8 N s backwards: it leaves at v = (−0.8, 0, 1.5) m/s with ω = (0, −35, 0) rad/s, and flies back until it lands again at t = t₁ + 2 ε V/g = 0.611621 s. Look for: the velocity and spin after the bounce, and the energy lost in it (slip work μ λ_n times the mean slip, plus (1 − ε²) of the normal part).

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate backspin-bounce --out backspin-bounce.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load("backspin-bounce")
traj = rb.simulate(scene)  # the scene's own integrator, step and duration

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=["position", "omega"], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [0.0, 0.2, 0.4, 0.6])

# %%
# The motion, as a 4-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/gallery-backspin-bounce.gif
#    :alt: backspin-bounce, animated
