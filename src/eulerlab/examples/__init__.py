"""Example Euler implementations to point the suites at (``eulerlab check eulerlab.examples.notes_formula``).

* :mod:`~eulerlab.examples.notes_formula`: the seed lecture notes' formulas, exactly as written
  there, mistakes included.
"""
