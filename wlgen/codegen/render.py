"""Jinja for the generated files: StrictUndefined, trim_blocks, lstrip_blocks, keep_trailing_newline.

Templates only substitute and loop; what they show is computed beforehand (emit_c's render
model, library.py).  A source checkout (or editable install) reads templates/ directly; an
installed wheel carries them as the package wlgen.templates.
"""

from __future__ import annotations

import functools
import importlib.resources
from typing import Any

import jinja2

from wlgen import SOURCE_TREE, licence

_SOURCE = SOURCE_TREE / "templates"


def _load(name):
    local = _SOURCE / name
    if local.is_file():
        return local.read_text(encoding="utf-8")
    try:
        return importlib.resources.files("wlgen.templates").joinpath(name).read_text(encoding="utf-8")
    except (FileNotFoundError, OSError, ModuleNotFoundError):
        return None


@functools.lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(_load),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    # Every template (and macros.jinja's preamble, imported without context) sees the licence lines.
    env.globals.update(spdx_line=licence.SPDX_LINE, terms=licence.TERMS)
    return env


def render(name: str, **ctx: Any) -> str:
    return environment().get_template(name).render(**ctx)
