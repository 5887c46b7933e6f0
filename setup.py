"""Build script. Metadata, dependencies and package data live in setup.cfg; the package
list is found here rather than written by hand, so a new subpackage cannot be left out of
the wheel. The data folders at the top level (``urdf/``, ``experiments/``) install as the
packages ``teaming.urdf`` and ``teaming.experiments``."""

from setuptools import find_packages, setup

DATA_PACKAGES = {"teaming.urdf": "urdf", "teaming.experiments": "experiments"}
"""Installed package -> the checkout folder it is built from."""

setup(
    packages=find_packages(include=["teaming", "teaming.*", "analysis", "analysis.*"]) + sorted(DATA_PACKAGES),
    package_dir=DATA_PACKAGES,
)
