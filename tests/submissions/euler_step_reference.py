from reference.integrators import euler_step  # noqa: F401
