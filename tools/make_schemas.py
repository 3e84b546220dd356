"""Write the parts of handeye/output/schemas/ that are derived, so they cannot drift from their source.

- ``study_results.schema.json`` is ``study.schema.json`` (the study's ``--json``) plus the results file's
  ``format`` tag, whose one value is :data:`handeye.experiments.study.RESULTS_FORMAT`.
- The transforms, translations and quaternions of ``calibrate`` and ``simulate`` are fixed-size arrays of
  numbers (4 × 4, 3, 4; a stack of 4 × 4 for ``W``): :data:`FIXED_ARRAYS`.

    python tools/make_schemas.py          # rewrite the files
    python tools/make_schemas.py --check  # exit 1 if a committed file differs (tests/output/test_schemas.py)
"""

import copy
import json
import sys
from pathlib import Path

from handeye.experiments.study import RESULTS_FORMAT

SCHEMAS = Path(__file__).resolve().parents[1] / "handeye" / "output" / "schemas"


def numbers(*shape: int) -> dict:
    """A nested array of exactly `shape` numbers (no nulls)."""
    node: dict = {"type": "number"}
    for n in reversed(shape):
        node = {"type": "array", "items": node, "minItems": n, "maxItems": n}
    return node


def stack_of(*shape: int) -> dict:
    """Any number (≥ 1) of arrays of `shape`."""
    return {"type": "array", "items": numbers(*shape), "minItems": 1}


#: schema file → top-level property → its exact shape.
FIXED_ARRAYS = {
    "calibrate": {"T_cam2gripper": numbers(4, 4), "T_gripper2cam": numbers(4, 4), "T_cam2base": numbers(4, 4),
                  "T_base2cam": numbers(4, 4), "translation_m": numbers(3), "quaternion_xyzw": numbers(4)},
    "simulate": {"X_true": numbers(4, 4), "X_est": numbers(4, 4), "W": stack_of(4, 4), "W_true": stack_of(4, 4)},
}


def with_fixed_arrays(schema: dict, fixed: dict) -> dict:
    out = copy.deepcopy(schema)
    for key, shape in fixed.items():
        if key not in out["properties"]:
            raise KeyError(f"{out['$id']}: no property {key!r} to fix")
        out["properties"][key] = shape
    return out


def study_results_from_study(study: dict) -> dict:
    out = copy.deepcopy(study)
    out["$id"] = "study_results.schema.json"
    out["title"] = "handeye study --save-results (read by handeye figures and handeye.experiments.study.load_results)"
    out["description"] = ("The results file of `handeye study --save-results PATH` (the study's JSON plus its format tag), "
                          "read by `handeye figures --results` and handeye.experiments.study.load_results; "
                          "results/study_full.json is one. Generated from study.schema.json by tools/make_schemas.py.")
    out["properties"] = {"format": {"const": RESULTS_FORMAT}, **out["properties"]}
    out["required"] = [*out["required"], "format"]
    return out


def _read(name: str) -> dict:
    return json.loads((SCHEMAS / f"{name}.schema.json").read_text(encoding="utf-8"))


def derived_schemas() -> dict[str, str]:
    """File name → the text it must hold."""
    texts = {name: with_fixed_arrays(_read(name), fixed) for name, fixed in FIXED_ARRAYS.items()}
    texts["study_results"] = study_results_from_study(_read("study"))
    return {f"{name}.schema.json": json.dumps(schema, indent=1, ensure_ascii=False) + "\n" for name, schema in texts.items()}


def main(argv: list[str]) -> int:
    stale = []
    for name, text in derived_schemas().items():
        path = SCHEMAS / name
        if path.read_text(encoding="utf-8") != text:
            stale.append(name)
            if "--check" not in argv:
                path.write_text(text, encoding="utf-8")
    if stale:
        print(("stale: " if "--check" in argv else "rewritten: ") + ", ".join(stale), file=sys.stderr)
    return 1 if stale and "--check" in argv else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
