import json
import subprocess
import sys

import numpy as np
import pytest

import handeye as he
from handeye.output.cli import main

VERDICTS = {"reproduced", "differs", "not recomputable"}


def test_verdicts_on_the_paper(report):
    verdicts = {q.name: q.verdict for q in report.quantities}
    assert [q.name for q in report.quantities] == list(he.SYMBOLS)
    for name in ("A", "B", "R", "T", "X", "err1"):
        assert verdicts[name] == "reproduced", name
    for name in ("eP", "err2"):
        assert verdicts[name] == "differs", name
    for name in ("W1", "W2", "W3", "a", "a2", "eR", "eT", "bP", "AX1", "XB1", "AX2", "XB2"):
        assert verdicts[name] == "not recomputable", name


def test_printed_t_comes_from_the_unorthonormalised_unrounded_r(report):
    T = report.quantity("T")
    assert T.max_abs_diff < float(T.tolerance.max())
    printed = T.printed
    for variant in ("gram_schmidt", "gram_schmidt_reversed", "polar", "printed_R", "cP_from_W2", "cP_from_W3"):
        assert np.abs(T.variants[variant] - printed).max() > float(T.tolerance.max()), variant


def test_recomputation_uses_corrected_inputs_only_where_audited(report, paper):
    assert set(report.corrections) == {"W1", "W2"}
    changed = np.argwhere(report.corrections["W1"] != paper.value("W1")).tolist()
    assert changed == [[1, 2], [2, 3]]


def test_first_order_bound_of_a_linear_function():
    f = lambda v: 2 * v["x"] - 3 * v["y"]  # noqa: E731
    bound = he.first_order_bound(f, {"x": np.array([1.0]), "y": np.array([2.0])}, {"x": np.array([0.1]), "y": np.array([0.01])})
    assert bound[0] == pytest.approx(2 * 0.1 + 3 * 0.01, rel=1e-6)


def test_tolerance_of_t_is_propagated_not_guessed(report):
    tol = report.quantity("T").tolerance
    assert np.all(tol > 5e-4)  # wider than the printed half-unit ...
    assert np.all(tol < 0.1)  # ... by the propagated rounding, not by a guess


def test_json_report_schema(tmp_path, capsys):
    path = tmp_path / "report.json"
    assert main(["reproduce", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    assert "Errata (" in out and "REPRODUCED" in out
    data = json.loads(path.read_text())
    assert set(data) == {"quantities", "errata", "readings"}
    assert set(data["readings"]) == {"results", "survive_geometry", "survive", "used_by_recomputation", "verdict"}
    for q in data["quantities"]:
        assert q["name"] in he.SYMBOLS and q["verdict"] in VERDICTS and isinstance(q["source"], str)
        assert isinstance(q["printed"], list) and isinstance(q["variants"], dict)
        if q["verdict"] == "not recomputable":
            assert q["recomputed"] is None and q["max_abs_diff"] is None
        else:
            assert np.shape(q["recomputed"]) == np.shape(q["printed"]) and isinstance(q["max_abs_diff"], float)
    R = next(q for q in data["quantities"] if q["name"] == "R")
    assert {"polar", "gram_schmidt", "gram_schmidt_reversed"} <= set(R["variants"])
    for e in data["errata"]:
        assert {"where", "index", "printed", "implied", "kind", "evidence"} <= set(e)
        assert e["index"] is None or all(isinstance(i, int) for i in e["index"])
    assert {"where": "W1", "index": [1, 2], "printed": -0.047, "implied": 0.047, "kind": "sign"}.items() <= next(
        e for e in data["errata"] if e["where"] == "W1" and e["index"] == [1, 2]).items()


def test_module_entry_point_runs():
    proc = subprocess.run([sys.executable, "-m", "handeye", "reproduce"], capture_output=True, text=True, check=True)
    assert proc.stdout.startswith("handeye — reproduction")


def test_cli_requires_a_command():
    with pytest.raises(SystemExit):
        main([])
