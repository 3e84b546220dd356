"""calibrate's design-strength stage: the weak-design warning, its console lines and its JSON."""

import numpy as np

from handeye.calibration.design_strength import rotation_content_from_poses
from handeye.experiments import designs
from handeye.realdata.pipeline.design import design_json, design_lines, design_warning
from handeye.world.scene import paper_scene

SCENE = paper_scene()


def test_a_weak_design_is_warned_with_its_numbers():
    weak = rotation_content_from_poses(designs.rotation_design(SCENE, n_images=16, angle_deg=9.65).Ts_gripper2base)
    w = design_warning(weak)
    assert w.code == "weak-design" and w.message.startswith("design: weak design: the largest rotation between two views is 19.3°")
    assert w.numbers["largest_angle_deg"] == np.degrees(weak.largest_angle_rad) and w.numbers["translation_factor"] > 2.5
    assert design_json(weak)["weak"] is True and design_json(weak)["largest_angle_deg"] == 19.3
    lines = design_lines(weak)
    assert lines[0].startswith("rotations: weak design") and all(len(x) <= 100 for x in lines) and len(lines) > 1


def test_a_rotation_rich_design_is_not_warned():
    rich = rotation_content_from_poses(designs.rotation_design(SCENE, n_images=16, angle_deg=30.0).Ts_gripper2base)
    assert design_warning(rich) is None and design_json(rich)["weak"] is False
    assert design_lines(rich)[0].startswith("rotations: the largest rotation between two views is 60.0°")
    assert design_lines(None) == []


def test_an_undetermined_direction_is_null_in_the_json():
    G = np.stack([np.eye(4)] * 4)
    for k in range(4):
        G[k, :3, :3] = [[np.cos(0.3 * k), -np.sin(0.3 * k), 0], [np.sin(0.3 * k), np.cos(0.3 * k), 0], [0, 0, 1]]
    assert design_json(rotation_content_from_poses(G))["translation_factor"] is None
