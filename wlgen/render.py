"""Jinja for the generated files: StrictUndefined, trim_blocks, lstrip_blocks, keep_trailing_newline.

Templates only substitute and loop; what they show is computed beforehand (emit_c's render
model, library.py).  A source checkout (or editable install) reads templates/ directly; an
installed wheel carries them as the package wlgen.templates.
"""

from __future__ import annotations

import functools
import importlib.resources
from pathlib import Path

import jinja2

_SOURCE = Path(__file__).resolve().parent.parent / "templates"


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
    return jinja2.Environment(loader=jinja2.FunctionLoader(_load), undefined=jinja2.StrictUndefined,
                              trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True, autoescape=False)


def render(name: str, **ctx) -> str:
    return environment().get_template(name).render(**ctx)
