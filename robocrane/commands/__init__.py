"""The commands of the ``robocrane`` CLI, one module per layer; each module has ``register(group)``."""
