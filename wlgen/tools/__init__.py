"""What runs on top of the backends: ``simulate`` and its worlds (``world_mujoco``, ``physics``),
``verify``, ``plot`` and ``size``."""
