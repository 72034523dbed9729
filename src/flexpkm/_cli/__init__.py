"""CLI command modules; each defines ``register(app)`` (discovered by :mod:`flexpkm.cli`)."""
