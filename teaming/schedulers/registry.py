"""Schedulers by name: ``@register("policy")`` on a class, ``make("policy", ...)`` to build one.

A user's own scheduler is registered the same way as the paper's three, and is
then accepted by the experiment config and ``python -m teaming.run``: from a
module named in ``[study] plugins``, or from an installed package that declares
an entry point in the ``teaming.schedulers`` group (loaded with the built-ins).
"""

from __future__ import annotations

import importlib
from importlib.metadata import entry_points
from typing import Any

from teaming.registry import Registry

ENTRY_POINT_GROUP = "teaming.schedulers"
"""Installed packages register schedulers by naming a module (or object) in this group."""


BUILTIN_MODULES: tuple[str, ...] = ("teaming.schedulers.fixed", "teaming.schedulers.plan",
                                     "teaming.schedulers.policy", "teaming.schedulers.policy_fast")
"""The built-in schedulers' modules: importing one runs its ``@register``."""


def _load_builtin() -> None:
    # The registry's deliberate lazy load: the scheduler modules import this one to register,
    # so it names them by string and imports them on first use, never at its own import.
    for module in BUILTIN_MODULES:
        importlib.import_module(module)
    for point in entry_points(group=ENTRY_POINT_GROUP):
        point.load()


_SCHEDULERS = Registry("scheduler", _load_builtin)
register = _SCHEDULERS.register
"""Class decorator that registers a scheduler class under ``name``."""


def available() -> list[str]:
    """Names of every registered scheduler, sorted."""
    return _SCHEDULERS.available()


def scheduler_class(name: str) -> type:
    """The class registered under ``name``; ValueError with a close match if unknown."""
    return _SCHEDULERS.get(name)


def config_sections() -> dict[str, type]:
    """``{section: config class}`` that the registered schedulers declare (``config_section``)."""
    out: dict[str, type] = {}
    for name in available():
        cls = scheduler_class(name)
        section, config_class = getattr(cls, "config_section", None), getattr(cls, "config_class", None)
        if section is not None and config_class is not None:
            if out.get(section, config_class) is not config_class:
                raise ValueError(f"scheduler {name!r} declares section [{section}] with another class")
            out[section] = config_class
    return out


def make(name: str, **kwargs: Any) -> Any:
    """A new scheduler of the class registered under ``name``, built with ``kwargs``."""
    return scheduler_class(name)(**kwargs)


def make_for(name: str, experiment: Any) -> Any:
    """The scheduler registered as ``name``, built from an experiment config: its ``motion`` and
    ``predictor`` sections, and the section the class declares, as the keyword of that name."""
    cls = scheduler_class(name)
    kwargs: dict[str, Any] = {"motion": experiment.motion, "predictor": experiment.predictor}
    if getattr(cls, "config_section", None):
        kwargs[cls.config_section] = experiment.section(cls.config_section)
    return cls(**kwargs)
