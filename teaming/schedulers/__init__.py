"""Robot methods behind one interface (see ``base.py``), chosen by name from a registry.

``from teaming.schedulers import register, scheduler_class`` is the public way to
register a scheduler and to look one up (to subclass a built-in one).
"""

from teaming.schedulers.registry import available, register, scheduler_class

__all__ = ["available", "register", "scheduler_class"]
