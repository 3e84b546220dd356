"""The setup object: eye-in-hand and eye-to-hand know their mount, holder and target-in-camera chain (issue 18, item 3)."""

import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import handeye as he
from handeye.core.setups import EYE_IN_HAND, EYE_TO_HAND, SETUPS, setup_named


def _random_transforms(rng, n):
    Rs = Rotation.random(n, random_state=rng).as_matrix()
    return np.stack([he.transform_from(R=R, t=rng.uniform(-500, 500, 3)) for R in Rs])


@pytest.mark.parametrize("setup", SETUPS)
def test_the_chain_closes_in_both_setups(setup, rng):
    s = setup_named(setup)
    Gs = _random_transforms(rng, 5)
    T_cam2mount, T_target2holder = _random_transforms(rng, 2)
    Ws = s.predicted_target2cam(Ts_gripper2base=Gs, T_cam2mount=T_cam2mount, T_target2holder=T_target2holder)
    # the target, put back in its holder from each view, is where it was held
    np.testing.assert_allclose(s.targets_in_holder(Ts_gripper2base=Gs, T_cam2mount=T_cam2mount, Ts_target2cam=Ws),
                               np.broadcast_to(T_target2holder, Gs.shape), rtol=0, atol=1e-9)
    # the same chain written in the base frame: camera in base · target in camera = target in base
    np.testing.assert_allclose(s.cameras_in_base(Ts_gripper2base=Gs, T_cam2mount=T_cam2mount) @ Ws,
                               s.targets_in_base(Ts_gripper2base=Gs, T_target2holder=T_target2holder), rtol=0, atol=1e-9)
    # the frames by name: eye-in-hand W = T_gripper2cam · T_base2gripper · T_target2base
    G, T, H = Gs[0], T_cam2mount, T_target2holder
    expected = (np.linalg.inv(T) @ np.linalg.inv(G) @ H) if setup == "eye_in_hand" else (np.linalg.inv(T) @ G @ H)
    np.testing.assert_allclose(Ws[0], expected, rtol=0, atol=1e-9)


def test_names_frames_and_the_other_setup():
    assert (EYE_IN_HAND.mount, EYE_IN_HAND.holder, EYE_IN_HAND.label) == ("gripper", "base", "eye-in-hand")
    assert (EYE_TO_HAND.mount, EYE_TO_HAND.holder, EYE_TO_HAND.label) == ("base", "gripper", "eye-to-hand")
    assert EYE_IN_HAND.other is EYE_TO_HAND and EYE_TO_HAND.other is EYE_IN_HAND
    assert setup_named(EYE_TO_HAND) is EYE_TO_HAND and setup_named("eye_to_hand") is EYE_TO_HAND
    with pytest.raises(ValueError, match=r"`mode`: expected one of \('eye_in_hand', 'eye_to_hand'\), got 'eye-in-hand'"):
        setup_named("eye-in-hand", "mode")


def test_no_module_compares_setup_strings():
    """Every module asks the Setup object, not the spelling (issue 18: 28 string comparisons in four modules before)."""
    package = Path(he.__file__).parent
    pattern = re.compile(r"""[!=]=\s*["']eye_(in|to)_hand["']|["']eye_(in|to)_hand["']\s*[!=]=""")
    found = [f"{p.relative_to(package)}:{k + 1}" for p in sorted(package.rglob("*.py")) if p.name != "setups.py"
             for k, line in enumerate(p.read_text(encoding="utf-8").splitlines()) if pattern.search(line)]
    assert found == []


def test_the_names_and_the_touch_follow_the_setup():
    assert EYE_IN_HAND.hand_eye_names == ("T_cam2gripper", "T_gripper2cam")
    assert EYE_TO_HAND.hand_eye_names == ("T_cam2base", "T_base2cam")
    assert EYE_IN_HAND.touch_possible and not EYE_TO_HAND.touch_possible  # the board origin in base coordinates


def test_the_setup_names_are_listed_once():
    """dataset.toml's `setup`, simulate's --setup and the schematic figure read core.setups.SETUPS (no typed copy)."""
    from pathlib import Path

    import handeye

    root = Path(handeye.__file__).parent
    copies = [f"{p.relative_to(root)}:{k}" for p in root.rglob("*.py") if p.name != "setups.py"
              for k, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
              if '("eye_in_hand", "eye_to_hand")' in line]
    assert copies == []
