"""Schedulers by name: ``@register("policy")`` on a class, ``make("policy", ...)`` to build one.

A user's own scheduler is registered the same way as the paper's three, and is
then accepted by the experiment config and ``python -m teaming.run``.
"""

from __future__ import annotations

import difflib
from typing import Any, Callable, TypeVar

_SCHEDULERS: dict[str, type] = {}

T = TypeVar("T", bound=type)


def register(name: str) -> Callable[[T], T]:
    """Class decorator that registers a scheduler class under ``name``."""

    def decorate(cls: T) -> T:
        if name in _SCHEDULERS and _SCHEDULERS[name] is not cls:
            raise ValueError(f"a scheduler named {name!r} is already registered")
        _SCHEDULERS[name] = cls
        cls.name = name
        return cls

    return decorate


def _load_builtin() -> None:
    # Importing the modules runs their @register decorators.
    from teaming.schedulers import fixed, plan, policy, policy_fast  # noqa: F401


def available() -> list[str]:
    """Names of every registered scheduler, sorted."""
    _load_builtin()
    return sorted(_SCHEDULERS)


def scheduler_class(name: str) -> type:
    """The class registered under ``name``; ValueError with a close match if unknown."""
    _load_builtin()
    try:
        return _SCHEDULERS[name]
    except KeyError:
        close = difflib.get_close_matches(name, list(_SCHEDULERS), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(
            f"unknown scheduler {name!r}{hint}: expected one of {', '.join(sorted(_SCHEDULERS))}"
        ) from None


def make(name: str, **kwargs: Any) -> Any:
    """A new scheduler of the class registered under ``name``, built with ``kwargs``."""
    return scheduler_class(name)(**kwargs)
