"""The package's lazy short names: every entry of ``handeye.SUBMODULES`` imports, and every library module has one."""

import importlib
import pkgutil

import pytest

import handeye as he


@pytest.mark.parametrize("short", sorted(he.SUBMODULES))
def test_short_name_imports_its_module(short):
    module = getattr(he, short)
    assert module.__name__ == f"handeye.{he.SUBMODULES[short]}"


def test_unknown_short_name_raises_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        he.nope  # noqa: B018


def test_public_modules_without_a_short_name_are_few():
    """New modules get a short name unless they are internal helpers listed here (so adding one is a choice)."""
    internal = {"paper.data",  # handeye.paper.data; the short name "paper_data" is the data package
                "realdata.bundle", "realdata.dataset", "realdata.formats", "realdata.calibrate",
                "realdata.simulated", "vision.targets", "calibration.names", "calibration.methods", "paper.audit.findings",
                "paper.audit.text", "paper.audit.repairs", "paper.audit.physics", "paper.audit.table1", "paper.audit.claims"}
    found = set()
    for info in pkgutil.walk_packages(he.__path__, prefix="handeye."):
        if info.ispkg or info.name.startswith("handeye.paper_data"):
            continue
        found.add(info.name.removeprefix("handeye."))
    missing = found - set(he.SUBMODULES.values()) - internal - {"__main__"}
    assert not missing, f"modules with neither a short name in handeye.SUBMODULES nor a place in the internal list: {sorted(missing)}"
    importlib.import_module("handeye")


def test_no_short_name_shadows_a_subpackage():
    """``handeye.paper_data`` is the data package; a short name of the same spelling would flip meaning once it is imported."""
    subpackages = {info.name.removeprefix("handeye.") for info in pkgutil.iter_modules(he.__path__, prefix="handeye.")}
    assert not set(he.SUBMODULES) & subpackages
