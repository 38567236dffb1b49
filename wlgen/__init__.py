"""wlgen: a kinematics compiler for wheeled rovers.

Vehicle YAML -> validated model (model.py) -> CasADi kinematics (kinematics.py)
-> dependency-free C (emit_c.py), with a Python backend (motion.py) and a C
backend (cbackend.py) that run the same commands.
"""

__version__ = "0.1.0"
#: Bumped whenever the layout of generated structs or the meaning of the C API changes.
ABI_VERSION = 1
