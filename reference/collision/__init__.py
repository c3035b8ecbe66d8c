"""Collisions: time of impact, contacts, classification by v_rel and the collision impulse."""
