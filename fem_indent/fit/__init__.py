"""``contactlab fit``: the material behind an indentation record, by least squares over FE runs
(docs/fit.md).

One module a job: :mod:`~fem_indent.fit.record` reads the record and the depth history the FE
follows, :mod:`~fem_indent.fit.halfspace` holds the half-space Hertz (Lee-Radok) and JKR models,
:mod:`~fem_indent.fit.adhesion` the JKR reading on any non-adhesive F(d), a(d) curve (the FE's
finite layer or the half space), :mod:`~fem_indent.fit.model` the FE forward model,
:mod:`~fem_indent.fit.solve` the least squares and its intervals, :mod:`~fem_indent.fit.outputs`
fit.json, fit.png and config.toml, :mod:`~fem_indent.fit.commands` the command.
"""
