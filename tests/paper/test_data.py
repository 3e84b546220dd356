import numpy as np
import pytest

import handeye as he


def test_every_symbol_is_present_with_its_source(paper):
    for sym in he.SYMBOLS:
        q = paper[sym]
        assert q.source and q.role in {"input", "result", "check"}
    assert paper["W1"].source == "eq. 14" and paper["T"].source == "eq. 24" and paper["err2"].source.startswith("Table 1, row 2")


def test_values_are_kept_as_printed_garbled_text_included(paper):
    assert paper["W1"].entry_text((2, 3)) == "12540218"
    assert paper.value("W1")[2, 3] == 12540218.0  # parsed, not corrected
    assert paper["err2"].entry_text((0, 2)) == "-0.05"


def test_parsed_values_match_the_text(paper):
    for sym in he.SYMBOLS:
        q = paper[sym]
        if q.is_matrix:
            for i, row in enumerate(q.text):
                assert [float(x) for x in row.split()] == q.value[i].tolist()
        else:
            assert [float(x) for x in q.text] == q.value.tolist()


def test_half_units_follow_the_printed_decimals(paper):
    assert paper.half_unit("W2")[0, 0] == pytest.approx(5e-4)
    assert paper.half_unit("W2")[3].tolist() == [0, 0, 0, 0]  # homogeneous row is exact
    assert paper.half_unit("bP").tolist() == pytest.approx([5e-3] * 3)
    assert paper.half_unit("eT").tolist() == pytest.approx([5e-3] * 3)  # "476" read at the controller's 2 decimals
    assert not paper.half_unit("eR").any() and not paper.half_unit("a").any()


def test_hardware_and_claims(paper):
    hw = paper.hardware
    assert hw["resolution_px"] == [752, 480] and hw["board_squares"] == [9, 7] and hw["square_mm"] == [30, 30]
    assert hw["focal_length_mm"] == 8
    values = {c["id"]: c.get("value") for c in paper.claims}
    assert values["max_rotation_error"] == "0.104" and values["max_translation_error"] == "1.873"


def test_unknown_symbol_error(paper):
    with pytest.raises(KeyError, match="no printed quantity 'W4'"):
        paper["W4"]


def test_paper_from_dict_requires_every_symbol():
    raw = he.raw_paper_data()
    del raw["quantities"]["bP"]
    with pytest.raises(ValueError, match=r"missing \['bP'\]"):
        he.paper_from_dict(raw)


def test_rounding_orthonormality_bound_covers_rounded_rotations(rng):
    bound = he.rounding_orthonormality_bound(5e-4)
    worst = 0.0
    for _ in range(2000):
        R = np.round(he.synthetic.random_rotation(rng), 3)
        worst = max(worst, he.orthonormality_error(R))
    assert worst <= bound
    assert bound == pytest.approx(2 * np.sqrt(3) * 5e-4, rel=1e-3)


def test_the_paper_moves_are_the_printed_shifts_to_the_mm(paper):
    """PAPER_MOVES_MM is not printed: it is |t(W2) − t(W1)| and |t(W3) − t(W2)| (W1's z repaired), rounded."""
    from handeye.paper.audit.repairs import corrections
    from handeye.paper.data import PAPER_MOVES_MM

    fixed = corrections(paper)
    t = {k: fixed.get(k, paper.value(k))[:3, 3] for k in ("W1", "W2", "W3")}
    lengths = (np.linalg.norm(t["W2"] - t["W1"]), np.linalg.norm(t["W3"] - t["W2"]))
    np.testing.assert_allclose(lengths, PAPER_MOVES_MM, rtol=0, atol=0.5)  # to the mm


def test_the_paper_moves_are_written_once():
    """A second copy of 37 and 55 on one line of the package source fails here: import PAPER_MOVES_MM."""
    import ast
    import io
    import tokenize
    from pathlib import Path

    package = Path(he.__file__).parent
    copies = []
    for path in sorted(package.rglob("*.py")):
        numbers: list[float] = []
        for tok in tokenize.generate_tokens(io.StringIO(path.read_text(encoding="utf-8")).readline):
            if tok.type == tokenize.NUMBER:
                numbers.append(ast.literal_eval(tok.string))
            elif tok.type == tokenize.NEWLINE:  # end of a logical line; comments and strings never count
                if 37.0 in numbers and 55.0 in numbers:
                    copies.append(f"{path.relative_to(package)}:{tok.start[0]}")
                numbers = []
    assert [c.split(":")[0] for c in copies] == ["paper/data.py"], copies
