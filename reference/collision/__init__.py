"""Collisions, as the lecture's steps: shapes, broad phase, contacts and normals (narrow phase), the time of
impact, classification by v_rel, impulses, resting contact, and the step that runs them in order.

    shapes.py          Kugel, Quader, Ebene, konvexes Polyeder (sphere, box, plane, convex)
    broad_phase.py     which pairs can meet within a step (sweep and prune)
    narrow_phase.py    step 2–3: all contacts (vertex–face, edge–edge), their normals and distances
    time_of_impact.py  step 1: the exact time of impact (root finding or bisection), nothing tunnels
    impulse.py         steps 4–6 for one contact: v_rel, classification, Δp, the new velocities
    contact_space.py   the contacts as one set: Jacobian G, mass matrices, W = G M⁻¹ Gᵀ, wrenches, islands
    response.py        several contacts at one instant (impacts in rounds), and resting contact forces
    friction.py        Coulomb's law at the contacts, in impacts and in resting contact
    world.py           the step with collisions, stage by stage
"""


class CollisionError(RuntimeError):
    """A contact situation a method cannot go on with; the simulator reports it as a SimulationError."""
