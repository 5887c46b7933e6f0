"""Robot methods behind one interface (see ``base.py``), chosen by name from a registry."""
