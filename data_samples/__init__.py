"""The bundled sample experiment and the documented configurations: data only (its model and
generator are :mod:`analysis.sample`; see the README)."""
