"""The two implementations of every command: the Python reference (``motion``, with the 2-arc planner
``plan2arc``) and the generated C compiled and called through ctypes (``cbackend``).  Use the compiler and
the front end, never the tools."""
