"""Every JSON output has a JSON Schema (handeye/output/schemas), and real outputs validate against it."""

import copy
import json
from pathlib import Path

import jsonschema  # the dev extra's: a missing validator fails here rather than skipping the check
import pytest

import handeye.output

SCHEMAS = Path(handeye.output.__file__).parent / "schemas"
ROOT = Path(__file__).resolve().parents[2]
#: The outputs that have a schema: each command's ``--json`` and the study's results file.
OUTPUTS = ("reproduce", "simulate", "compare", "achievable", "study", "study_results", "calibrate")


def validator(name: str):
    schema = json.loads((SCHEMAS / f"{name}.schema.json").read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def test_one_schema_per_json_output_and_no_other():
    assert sorted(p.name for p in SCHEMAS.glob("*.json")) == sorted(f"{n}.schema.json" for n in OUTPUTS)
    for name in OUTPUTS:
        schema = validator(name).schema
        assert schema["$schema"].endswith("2020-12/schema") and schema["description"] and schema["required"]


def test_the_derived_schemas_are_what_their_generator_writes():
    """study_results is study plus its format tag, and the fixed-size arrays are fixed (tools/make_schemas.py)."""
    import subprocess
    import sys

    run = subprocess.run([sys.executable, str(ROOT / "tools" / "make_schemas.py"), "--check"], capture_output=True, text=True)
    assert run.returncode == 0, f"run `python tools/make_schemas.py`: {run.stderr}"


def test_the_study_results_format_is_the_loaders_one():
    from handeye.experiments.study import RESULTS_FORMAT

    v = validator("study_results")
    data = json.loads((ROOT / "results" / "study_full.json").read_text(encoding="utf-8"))
    assert data["format"] == RESULTS_FORMAT and v.is_valid(data)
    assert not v.is_valid({**data, "format": "something-else/9"})  # load_results refuses it, so must the schema


def test_the_committed_study_results_validate():
    validator("study_results").validate(json.loads((ROOT / "results" / "study_full.json").read_text(encoding="utf-8")))


@pytest.mark.slow
@pytest.mark.parametrize("name", OUTPUTS)
def test_real_outputs_validate(command_runs, name):
    status, _, data = command_runs[name]
    assert status == 0
    validator(name).validate(data)


@pytest.mark.slow
def test_the_schemas_refuse_what_the_outputs_never_hold(command_runs):
    """The schemas are not `{}`: a missing key, a renamed key or a wrong type in a real output is refused."""
    cases = {
        "calibrate": [lambda d: d.pop("translation_m"), lambda d: d.update(quaternion_xyzw="0 0 0 1"),
                      lambda d: d["views"][0].update(image=3), lambda d: d.pop("T_gripper2cam"),
                      lambda d: d.update(setup="eye_on_hand"), lambda d: d.update(quaternion_xyzw=[None, None]),
                      lambda d: d.update(translation_m=[]), lambda d: d.update(T_cam2gripper=[[1.0]]),
                      lambda d: d["T_gripper2cam"][3].append(0.0)],
        "compare": [lambda d: d["methods"][0].pop("rotation_rms_deg"), lambda d: d["settings"].update(trial=3)],
        "study": [lambda d: d["sweeps"][0]["rotation_deg"].update(rms="0.1"), lambda d: d.update(format="results")],
        "study_results": [lambda d: d.pop("format"), lambda d: d.update(format="something-else/9")],
        "reproduce": [lambda d: d["quantities"][0].update(verdict=None)],
        "simulate": [lambda d: d.update(X_est=[[1.0, "0"]]), lambda d: d.update(X_true=[[1.0] * 4] * 3),
                     lambda d: d.update(W=[])],
        "achievable": [lambda d: d["cells"]["nominal"]["rows"][0].pop("bound")],
    }
    for name, mutations in cases.items():
        v = validator(name)
        for mutate in mutations:
            data = copy.deepcopy(command_runs[name][2])
            mutate(data)
            assert not v.is_valid(data), name
