"""The front end: the vehicle file (``spec``: its keys; ``model``: YAML -> a validated ``Vehicle``) and the
``exec`` command lines (``commands``).  Uses only the contract modules (``wlgen.abi``, ``wlgen.exact``)."""
