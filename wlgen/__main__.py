# SPDX-License-Identifier: MIT
"""``python3 -m wlgen``: the ``wlgen`` command (wlgen.cli), for an environment whose scripts are not on PATH."""

import sys

from wlgen.cli import main

sys.exit(main())
