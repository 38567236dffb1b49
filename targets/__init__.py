# SPDX-License-Identifier: MIT
"""The firmware-target harness (start-up code, linker script, semihosting, image mains, m4image.py), installed as wlgen.targets."""
