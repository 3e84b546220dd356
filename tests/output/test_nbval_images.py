"""nbval, with this repository's options (pyproject.toml's addopts), on figures: a stored PNG that differs from the
one a run produces passes (image bytes are not compared, so a font or library difference cannot break CI), a figure
cell whose code raises fails, and a changed text form of a figure fails (the text is compared). And no stored
output of any notebook is the text a bare matplotlib figure leaves (``<Figure size …>``), every cell that shows a
figure stores it as PNG."""

import base64
import json
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "notebooks").rglob("*.ipynb"))

# A tiny figure through the public display path, as the notebooks show them.
FIGURE_CELL = """from handeye.output import figures
from handeye.output.display import show_figure
import numpy as np
show_figure(figures.figure_images([np.zeros((4, 6), dtype=np.uint8)], ["tiny"]), alt="tiny figure")"""
FIGURE_TEXT = "[figure: tiny figure]"
# A valid 1 × 1 PNG: certainly not the bytes the cell produces.
OTHER_PNG = base64.b64encode(bytes.fromhex(
    "89504e470d0a1a0a0000000d4948445200000001000000010806000000"
    "1f15c4890000000d49444154789c6360000002000154a24f5d0000000049454e44ae426082")).decode()


def _notebook(path: Path, source: str, *, text: str = FIGURE_TEXT) -> Path:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    cell = nbformat.v4.new_code_cell(source, execution_count=1)
    cell.outputs = [nbformat.v4.new_output("execute_result", data={"image/png": OTHER_PNG, "text/plain": text}, execution_count=1)]
    nb.cells = [cell]
    nbformat.write(nb, path)
    return path


def _nbval(notebook: Path) -> subprocess.CompletedProcess:
    """pytest on `notebook` with the repository's configuration (its addopts: --nbval, --nbval-current-env, the sanitizer)."""
    return subprocess.run([sys.executable, "-m", "pytest", "-c", str(ROOT / "pyproject.toml"), "--rootdir", str(ROOT),
                           "-p", "no:xdist", "-q", str(notebook)], cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_repository_options_include_nbval_without_image_comparison():
    import tomllib

    addopts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["addopts"]
    assert "--nbval" in addopts.split() and "--nbdime" not in addopts  # --nbdime would make nbval compare images


@pytest.mark.slow
def test_a_different_stored_png_passes(tmp_path):
    run = _nbval(_notebook(tmp_path / "png_differs.ipynb", FIGURE_CELL))
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert "1 passed" in run.stdout


@pytest.mark.slow
def test_a_figure_cell_that_raises_fails(tmp_path):
    source = FIGURE_CELL.replace("figures.figure_images([np.zeros((4, 6), dtype=np.uint8)], [\"tiny\"])",
                                 "figures.figure_study({}, quantity=\"rotation_deg\")")  # no study result: raises KeyError
    assert source != FIGURE_CELL
    run = _nbval(_notebook(tmp_path / "figure_raises.ipynb", source))
    assert run.returncode == 1 and "1 failed" in run.stdout and "KeyError" in run.stdout, run.stdout[-3000:]


@pytest.mark.slow
def test_a_changed_text_form_fails(tmp_path):
    """The control: nbval does compare this output — only its image bytes are skipped."""
    run = _nbval(_notebook(tmp_path / "text_differs.ipynb", FIGURE_CELL, text="[figure: another title]"))
    assert run.returncode == 1 and "1 failed" in run.stdout, run.stdout[-3000:]


def _outputs(path: Path):
    for k, cell in enumerate(json.loads(path.read_text())["cells"]):
        if cell["cell_type"] == "code":
            yield k, cell, cell.get("outputs", [])


def _texts(output) -> list[str]:
    parts = [output.get("text", "")] + [v for v in output.get("data", {}).values() if isinstance(v, (str, list))]
    return ["".join(p) if isinstance(p, list) else p for p in parts]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[str(p.relative_to(ROOT)) for p in NOTEBOOKS])
def test_no_stored_output_is_a_bare_figure_repr(path):
    bad = [k for k, _, outputs in _outputs(path) for o in outputs if any("<Figure size" in t for t in _texts(o))]
    assert not bad, f"{path.name}: cells {bad} store `<Figure size …>` instead of the picture (use show_figure)"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[str(p.relative_to(ROOT)) for p in NOTEBOOKS])
def test_every_cell_that_shows_a_figure_stores_a_png(path):
    missing = [k for k, cell, outputs in _outputs(path) if "show_figure(" in "".join(cell["source"])
               and not any("image/png" in o.get("data", {}) for o in outputs)]
    assert not missing, f"{path.name}: cells {missing} call show_figure but store no PNG (execute the notebook)"
