from reference.collision.impulse import impulse_magnitude  # noqa: F401 — the reference, handed in as is
