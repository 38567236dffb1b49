"""wlgen: a kinematics compiler for wheeled rovers.

The pipeline, one subpackage a stage (imports go only downwards; tests/test_architecture.py checks it):

- ``wlgen.abi``, ``wlgen.exact``, ``wlgen.licence``: the contract every stage shares (C and Python
  constants, enums and layouts; exact arithmetic; the licence text).
- ``wlgen.frontend``: the vehicle file -> a validated ``Vehicle`` (``spec``, ``model``); ``exec`` command lines.
- ``wlgen.codegen``: ``Vehicle`` -> CasADi maps -> C text (``kinematics``, ``cgen``, ``emit_c``, ...) and
  the output folder (``outdir``).
- ``wlgen.backends``: the Python reference (``motion``, ``plan2arc``) and the compiled C (``cbackend``).
- ``wlgen.tools``: ``simulate`` and its worlds, ``verify``, ``plot``, ``size``.
- ``wlgen.cli``: the ``wlgen`` command; ``wlgen.api``: the same as Python calls (``wlgen.load``,
  ``wlgen.generate``, re-exported here and imported on first use, so ``import wlgen`` stays light).
"""

import importlib
from pathlib import Path

__version__ = "0.1.0"
#: Bumped whenever the layout of generated structs or the meaning of the C API changes.
ABI_VERSION = 1
#: The source tree this package sits in when it runs from a checkout (templates/, csrc/, cmake/, vehicles/
#: beside wlgen/); an installed package has its data as the packages wlgen.templates, wlgen.csrc, ...
SOURCE_TREE = Path(__file__).resolve().parent.parent

#: The Python API's names (wlgen.api), importable as ``wlgen.load`` etc.
_API = ("load", "generate", "Vehicle", "WlgenError", "Info", "Plan", "Segment", "WheelCommand", "Forward", "Simulation")


def __getattr__(name: str):
    """``wlgen.load``, ``wlgen.generate``, ...: wlgen.api, imported when first used (PEP 562)."""
    if name in _API:
        return getattr(importlib.import_module("wlgen.api"), name)
    raise AttributeError(f"module 'wlgen' has no attribute {name!r}")
