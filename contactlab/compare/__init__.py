"""compare: the FE solver and the lattice on the same contact problems (``contactlab compare``).

- the mapping of lattice units onto the FE run's (mm, MPa, N, s) is :mod:`adhesion.units`
  (``contactlab curves --run`` uses it too).
- :mod:`contactlab.compare.field`: the lattice's surface pressure from a snapshot, and binning about the
  indenter's axis.
- :mod:`contactlab.compare.runs`: an FE run directory and a lattice run directory read into common curves
  F(d), a(d), p(r), u_z(r) (bad input refused with one line).
- :mod:`contactlab.compare.discrepancy`: FE against lattice (and a reference) on those curves.
- :mod:`contactlab.compare.problems`: the built-in problems, each run both ways.
- :mod:`contactlab.compare.report`: ``compare.csv``, ``summary.json``, ``compare.png``.

See docs/compare.md.
"""
