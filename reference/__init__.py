"""reference: a readable rigid-body simulator, written next to the lecture's slides.

    import reference as rb
    scene = rb.load_scene("scene.toml")
    traj = rb.simulate(scene, integrator="rk4", dt=1e-3)
"""
