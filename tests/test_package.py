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
                "calibration.bundle", "calibration.levenberg_marquardt", "world.projection", "realdata.dataset", "realdata.formats", "realdata.calibrate",
                "realdata.simulated", "vision.targets", "vision.orientation", "vision.symmetry_choice", "vision.jitter",
                "vision.opencv_targets", "vision.opencv_handeye",
                "realdata.pose_rows", "realdata.row_readings", "realdata.filestorage", "realdata.writing", "realdata.converters", "realdata.pose_file", "realdata.tables", "realdata.simulated_world", "realdata.simulated_truth", "calibration.names", "calibration.methods",
                "calibration.problem", "calibration.fits", "experiments.raw_solvers",
                *(f"calibration.full_model.{m}" for m in ("priors", "layout", "model", "solver", "bound", "fit")), "paper.audit.findings",
                "paper.audit.text", "paper.audit.repairs", "paper.audit.physics", "paper.audit.table1", "paper.audit.claims",
                # parts whose names their parent module re-exports (study, planning, noise, solvers)
                "experiments.study_cells", "experiments.study_results", "experiments.planning_table", "experiments.planning_advice",
                "experiments.noise_bounds", "calibration.consistency",
                # calibrate's stages: handeye.realdata.calibrate is their public path
                *(f"realdata.pipeline.{m}" for m in ("records", "measurement", "conventions", "fitting", "crossval", "priors", "corrections",
                                                     "uncertainty", "bootstrap", "report", "run", "design", "bad_views",
                                                     "disagreement")),
                *(f"output.figures.{m}" for m in ("canvas", "style", "drawing", "paper", "study", "calibration", "schematic")),
                "output.commands", "output.outputs", "vision.pose_noise", "output.book_pages", "output.book_links", "output.book_render",
                "paper.constraints"}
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


# ---------------------------------------------------------------- the package as a package (issue 17, items 2 and 5)
import subprocess
import sys
import tarfile
import tomllib
import zipfile
from pathlib import Path

from handeye.output import cli

ROOT = Path(__file__).resolve().parents[1]


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def test_the_version_has_one_source():
    """pyproject.toml reads handeye.__version__ (no second copy to forget), and the installed metadata agrees."""
    import importlib.metadata

    project = _pyproject()
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "handeye.__version__"}
    assert importlib.metadata.version("handeye") == he.__version__


def test_version_flag_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out == f"handeye {he.__version__}\n"


@pytest.mark.parametrize("name, module", [("estimate_x", "handeye.calibration.methods"), ("load_dataset", "handeye.realdata.dataset"),
                                          ("calibrate_dataset", "handeye.realdata.calibrate"),
                                          ("calibrate_hand_eye", "handeye.calibration.opencv_compat")])
def test_entry_points_at_the_top_level(name, module):
    function = getattr(he, name)
    assert function is getattr(importlib.import_module(module), name)
    assert name in dir(he)


def test_top_level_entry_points_are_imported_on_first_use():
    """``import handeye`` does not pay for the real-data pipeline (scipy.stats, ~1 s) until a user asks for it."""
    code = ("import sys, handeye as he; assert 'handeye.realdata.calibrate' not in sys.modules; "
            "he.calibrate_dataset; assert 'handeye.realdata.calibrate' in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_extras_library_alone_notebooks_and_dev():
    """The library needs no extra; ``notebooks`` brings Jupyter and the book but not selenium; ``dev`` (CI) is a superset."""
    project = _pyproject()["project"]
    extras = {k: {_requirement_name(r) for r in v} for k, v in project["optional-dependencies"].items()}
    assert {"handeye[book]", "jupyter", "ipykernel", "nbclient", "nbformat"} <= extras["notebooks"]
    assert {"nbconvert", "nbformat", "jupyter-server-mathjax"} <= extras["book"]
    assert "selenium" not in extras["notebooks"] | extras["book"]
    assert {"handeye[notebooks]", "pytest", "nbval", "selenium", "jsonschema", "build"} <= extras["dev"]
    assert not any(_requirement_name(r) in {"jupyter", "ipykernel", "nbconvert", "selenium", "pytest"} for r in project["dependencies"])


def _requirement_name(requirement: str) -> str:
    import re

    return re.split(r"[<>=!~ ;]", requirement, maxsplit=1)[0].lower()


def test_the_committed_study_ships_as_package_data():
    """``figures`` reads the committed study through importlib.resources (handeye.results), which is results/ here."""
    from handeye.experiments import study

    path = study.committed_results_path()
    assert path.samefile(ROOT / "results" / "study_full.json")
    assert study.load_results()["preset"] == "full"


def test_book_from_an_install_says_in_one_line_what_it_needs(tmp_path, monkeypatch, capsys):
    """Installed, the package has no notebooks beside it: one line says to build from a checkout or pass --source."""
    from handeye.output import book

    monkeypatch.setattr(book, "default_source_dir", lambda: tmp_path / "site-packages")  # what an install sees
    assert cli.main(["book", str(tmp_path / "book")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--source" in err and "checkout" in err, err
    assert not (tmp_path / "book").exists()


def _repository_files() -> dict[str, list[str]]:
    """What the wheel must hold (path inside the wheel), from the repository's folders."""
    python = [p.relative_to(ROOT).as_posix() for p in (ROOT / "handeye").rglob("*.py") if "__pycache__" not in p.parts]
    data = {f"handeye/paper_data/{p.name}": p for p in (ROOT / "paper_data").glob("*.toml")}
    data |= {f"handeye/results/{p.name}": p for p in (ROOT / "results").glob("*.json")}
    data |= {p.relative_to(ROOT).as_posix(): p for p in (ROOT / "handeye" / "output" / "schemas").glob("*.json")}
    return {"python": sorted(python), "data": sorted(data), "sdist_data": sorted(p.relative_to(ROOT).as_posix() for p in data.values())}


def _copy_of_the_checkout(dest: Path) -> Path:
    """What a build reads (package, data folders, configuration, README), copied so that no build/ is left in the checkout."""
    import shutil

    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for folder in ("handeye", "paper_data", "results"):
        shutil.copytree(ROOT / folder, dest / folder, ignore=ignore)
    for name in ("setup.py", "pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, dest / name)
    return dest


def _build(source: Path, kind: str, outdir: Path) -> Path:
    done = subprocess.run([sys.executable, "-m", "build", f"--{kind}", "--outdir", str(outdir), str(source)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    (built,) = outdir.glob("handeye-*.whl" if kind == "wheel" else "handeye-*.tar.gz")
    return built


@pytest.mark.slow
def test_the_wheel_and_sdist_hold_every_module_and_the_data(tmp_path):
    """Build the wheel straight from the source tree, as ``pip install .`` does, and the sdist: every handeye/**/*.py,
    paper.toml, the study results and the JSON Schemas are inside (a hand-kept package list once left
    handeye.paper.audit out of the wheel, and every command failed with ModuleNotFoundError)."""
    pytest.importorskip("build", reason="the `build` package (in the dev extra) is needed to build the wheel")
    source = _copy_of_the_checkout(tmp_path / "checkout")
    probe = "handeye/output/schemas/_probe.schema.json"  # a schema of the copy: shipped whether or not the checkout has any yet
    (source / probe).parent.mkdir(exist_ok=True)
    (source / probe).write_text("{}\n", encoding="utf-8")
    wheel = _build(source, "wheel", tmp_path / "dist")
    sdist = _build(source, "sdist", tmp_path / "dist")
    assert wheel.name.startswith(f"handeye-{he.__version__}-")
    expected = _repository_files()
    expected["data"].append(probe)
    expected["sdist_data"].append(probe)
    assert "handeye/paper/audit/__init__.py" in expected["python"] and "handeye/results/study_full.json" in expected["data"]
    with zipfile.ZipFile(wheel) as z:
        inside = set(z.namelist())
        metadata = z.read(f"handeye-{he.__version__}.dist-info/METADATA").decode()
    missing = [p for p in expected["python"] + expected["data"] if p not in inside]
    assert not missing, f"left out of the wheel: {missing}"
    assert not [p for p in inside if p.split("/")[0] not in ("handeye", f"handeye-{he.__version__}.dist-info")], "stray top-level folders"
    assert "Provides-Extra: notebooks" in metadata
    with tarfile.open(sdist) as t:
        in_sdist = {name.split("/", 1)[1] for name in t.getnames() if "/" in name}
    missing = [p for p in expected["python"] + expected["sdist_data"] + ["setup.py", "pyproject.toml"] if p not in in_sdist]
    assert not missing, f"left out of the sdist: {missing}"
