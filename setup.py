"""Package discovery for setuptools; everything else is configured in pyproject.toml.

Every folder under ``handeye/`` is found (a package, or data such as ``output/schemas/``), so a new
subpackage cannot be left out of the wheel (a hand-kept list once left ``handeye.paper.audit`` out;
tests/test_package.py builds the wheel and checks).
Two data folders stay at the top of the repository, where the README and the notebooks name them, and
ship inside the package by pyproject.toml's ``package-dir``: ``paper_data/`` as ``handeye.paper_data``
and ``results/`` as ``handeye.results``.  pyproject.toml cannot say "discovered packages plus these
two", hence this file.
"""

from pathlib import Path

from setuptools import find_namespace_packages, setup

DATA_PACKAGES = ["handeye.paper_data", "handeye.results"]

setup(packages=find_namespace_packages(where=str(Path(__file__).parent), include=["handeye", "handeye.*"]) + DATA_PACKAGES)
