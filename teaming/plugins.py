"""A user's own modules, named in ``[study] plugins``: imported before the conditions are checked,
so the schedulers (and their config sections) they register are accepted like the built-in ones.

An entry is a module name found on ``sys.path`` (``"my_lab.schedulers"``) or a
``.py`` file; a bare name with a file ``<name>.py`` next to the config file is that
file. Files are recorded by their absolute path, so worker processes, which
start fresh, import the same code (``load_plugins`` runs before every trial).
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any


class PluginError(ValueError):
    """A plugin that cannot be found or imported; the message is one line."""


def resolve_plugins(entries: Any, config_dir: Path | None) -> list[str]:
    """The entries with file names made absolute: ``name.py`` next to the config, or a path given."""
    if isinstance(entries, str) or not isinstance(entries, (list, tuple)):
        raise PluginError("expected a list of module names or .py files")
    resolved = []
    for entry in entries:
        if not isinstance(entry, str) or not entry.strip():
            raise PluginError("expected a list of module names or .py files")
        path = Path(entry)
        if entry.endswith(".py"):
            if not path.is_absolute() and config_dir is not None:
                path = config_dir / path
            if not path.is_file():
                raise PluginError(f"{entry!r}: no such file")
            resolved.append(str(path.resolve()))
        elif config_dir is not None and (config_dir / f"{entry}.py").is_file():
            resolved.append(str((config_dir / f"{entry}.py").resolve()))
        else:
            resolved.append(entry)
    return resolved


_LOADED: dict[str, Any] = {}


def load_plugins(entries: Iterable[str]) -> None:
    """Import every entry once per process (a module name, or an absolute ``.py`` path)."""
    for entry in entries:
        if entry in _LOADED:
            continue
        try:
            if entry.endswith(".py"):
                path = Path(entry)
                name = f"teaming_plugin_{path.stem}"
                spec = importlib.util.spec_from_file_location(name, path)
                if spec is None or spec.loader is None:
                    raise ImportError(f"cannot load {path}")
                module = importlib.util.module_from_spec(spec)
                sys.modules[name] = module  # so that its classes pickle by reference
                spec.loader.exec_module(module)
            else:
                module = importlib.import_module(entry)
        except PluginError:
            raise
        except Exception as exc:  # a plugin's own error is the user's to see, in one line
            raise PluginError(f"cannot import {entry!r}: {type(exc).__name__}: {exc}".splitlines()[0]) from None
        _LOADED[entry] = module
