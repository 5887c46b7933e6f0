"""Schedulers by name: ``@register("policy")`` on a class, ``make("policy", ...)`` to build one.

A user's own scheduler is registered the same way as the paper's three, and is
then accepted by the experiment config and ``python -m teaming.run``.
"""

from __future__ import annotations

from typing import Any

from teaming.registry import Registry


def _load_builtin() -> None:
    # Importing the modules runs their @register decorators.
    from teaming.schedulers import fixed, plan, policy, policy_fast  # noqa: F401


_SCHEDULERS = Registry("scheduler", _load_builtin)
register = _SCHEDULERS.register
"""Class decorator that registers a scheduler class under ``name``."""


def available() -> list[str]:
    """Names of every registered scheduler, sorted."""
    return _SCHEDULERS.available()


def scheduler_class(name: str) -> type:
    """The class registered under ``name``; ValueError with a close match if unknown."""
    return _SCHEDULERS.get(name)


def make(name: str, **kwargs: Any) -> Any:
    """A new scheduler of the class registered under ``name``, built with ``kwargs``."""
    return scheduler_class(name)(**kwargs)
