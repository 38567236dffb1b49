"""The licence of wlgen and of the C it generates.

wlgen is MIT licensed (LICENSE; ``license`` in pyproject.toml).  Every file of csrc/ and every
file ``wlgen generate`` writes starts with :data:`SPDX_LINE`, and says in its preamble, in the
words of :data:`TERMS`, under which terms firmware may ship it: LICENSE's last section adds a
permission for the generated files (the vehicle files and the copy of csrc/ in OUTPUT/wl/) to be
shipped under any terms without attribution, as protoc's and nanopb's output may.
"""

#: SPDX expression of wlgen, of csrc/ and of what it generates (pyproject.toml's ``license``).
SPDX = "MIT"
#: The first line of every C file of csrc/ and of a generate output.
SPDX_LINE = f"/* SPDX-License-Identifier: {SPDX} */"
#: The terms, as the preamble of a generated file (and the header of a csrc/ file) states them.
TERMS = (
    "Firmware may ship this file, changed or not, in source or object form, under terms of",
    "its choice and without this notice or any other attribution: the additional permission",
    "for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).",
)
