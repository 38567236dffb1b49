# SPDX-License-Identifier: MIT
# pre-commit (https://pre-commit.com) hook: the committed generated folder is what this wlgen writes for the
# vehicle files being committed. In your .pre-commit-config.yaml (docs/integration.md):
#
#   - repo: https://.../wlgen
#     rev: <tag>
#     hooks:
#       - id: wlgen-check
#         args: [-o, generated]        # your generated folder
#         files: ^vehicles/            # your vehicle files (the default takes every .yaml/.yml)
- id: wlgen-check
  name: wlgen generate --check
  description: the generated C folder (-o) is what wlgen generates for the vehicle files
  entry: wlgen generate --check
  language: python
  files: \.ya?ml$
  types: [file]
  require_serial: true
