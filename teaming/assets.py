"""Where the package's data files (URDFs, experiment TOMLs) live: the installed package data,
read through ``importlib.resources``, never the working directory."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def _data_dir(package: str, checkout_name: str) -> Path:
    """The folder of the data package ``package`` (``teaming.urdf``...).

    Installed (a wheel, or an editable install) it is the package's own folder.
    Only where the package is not importable at all, a bare checkout put on
    ``PYTHONPATH``, is it the folder ``checkout_name`` beside ``teaming/``.
    """
    try:
        return Path(str(resources.files(package)))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parent.parent / checkout_name


def urdf_dir() -> Path:
    """Folder holding ``herb.urdf``, ``human_arm.urdf``, ``table.urdf``, ``gift_box.urdf``."""
    return _data_dir("teaming.urdf", "urdf")


def urdf_path(name: str) -> Path:
    """Path of the URDF file ``name`` (e.g. ``"herb.urdf"``); FileNotFoundError if absent."""
    path = urdf_dir() / name
    if not path.is_file():
        raise FileNotFoundError(f"URDF {name!r} not found in {urdf_dir()}")
    return path


def experiments_dir() -> Path:
    """Folder holding the bundled experiment TOML files."""
    return _data_dir("teaming.experiments", "experiments")


def bundled_experiments() -> dict[str, Path]:
    """Every bundled experiment, by name (the file's stem): ``{"gift_wrap": .../gift_wrap.toml, ...}``."""
    return {path.stem: path for path in sorted(experiments_dir().glob("*.toml"))}
