"""The compiler: a validated ``Vehicle`` -> CasADi maps (``kinematics``, ``admissible``) -> C text
(``cgen``, ``render``, ``library``, ``emit_c``: a pure function to ``{relative path: text}``); the output
folder's layout (``cbuild``) and its atomic, locked update (``outdir``).  Uses the front end, never
the backends or the tools."""
