import numpy as np
import pytest

from handeye.calibration import methods, names
from handeye.experiments import designs
from handeye.world.camera import project_points
from handeye.world.scene import paper_scene


@pytest.fixture(scope="module")
def design():
    return designs.translation_design(paper_scene(distortion=True), 3)


def test_every_translation_method_is_exact_through_the_dispatcher(design):
    corners = [project_points(design.camera, T, design.board.corners) for T in design.Ts_target2cam]
    for m in names.TRANSLATION_METHODS:
        X = methods.estimate_x(m, Ts_gripper2base=design.Ts_gripper2base, Ts_target2cam=design.Ts_target2cam, corners=corners,
                               board=design.board, camera=design.camera, p_base_touched=design.T_target2base[:3, 3])
        np.testing.assert_allclose(X, design.T_gripper2cam, atol=1e-6, err_msg=m)


def test_one_list_of_method_names():
    assert set(names.METHODS) == set(names.TRANSLATION_METHODS) | set(names.ROTATION_DESIGN_METHODS) | set(names.FULL_MODEL_METHODS)
    assert names.FULL_MODEL_METHODS == ("ba_full",)  # other modules code against this name
    assert len(names.METHODS) == len(set(names.METHODS))


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"method": "svd"}, r"`method`: expected one of paper, .*, got 'svd'"),
    ({"method": "paper", "p_base_touched": None}, r"`p_base_touched`: the method 'paper' needs the touched board origin"),
    ({"method": "ba_reprojection", "corners": None}, r"`corners`, `board`, `camera`: the reprojection bundle adjustment needs all three"),
    ({"method": "ba_full", "corners": None}, r"`corners`, `board`, `camera`: the full-model bundle adjustment needs all three"),
])
def test_bad_calls(design, kwargs, match):
    args = {"Ts_gripper2base": design.Ts_gripper2base, "Ts_target2cam": design.Ts_target2cam, "corners": None, "board": design.board,
            "camera": design.camera, "p_base_touched": design.T_target2base[:3, 3]}
    method = kwargs.pop("method")
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        methods.estimate_x(method, **args)
