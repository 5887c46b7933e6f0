"""Where the package's data files (URDFs, experiment TOMLs) live, installed or not."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def _data_dir(checkout_name: str, package: str) -> Path:
    """The folder ``checkout_name`` beside the package in a checkout, else the installed copy."""
    sibling = Path(__file__).resolve().parent.parent / checkout_name
    if sibling.is_dir():
        return sibling
    return Path(str(resources.files(package)))


def urdf_dir() -> Path:
    """Folder holding ``herb.urdf``, ``human_arm.urdf``, ``table.urdf``, ``gift_box.urdf``."""
    return _data_dir("urdf", "teaming.urdf")


def urdf_path(name: str) -> Path:
    """Path of the URDF file ``name`` (e.g. ``"herb.urdf"``); FileNotFoundError if absent."""
    path = urdf_dir() / name
    if not path.is_file():
        raise FileNotFoundError(f"URDF {name!r} not found in {urdf_dir()}")
    return path


def experiments_dir() -> Path:
    """Folder holding the bundled experiment TOML files."""
    return _data_dir("experiments", "teaming.experiments")
