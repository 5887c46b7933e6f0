"""Statistics, figures and reports over a results folder written by ``python -m teaming.run``."""
