"""Eye-in-hand and eye-to-hand: where the camera is mounted, where the target is held, and the chain between them.

The setup strings ``"eye_in_hand"`` and ``"eye_to_hand"`` stay the public spelling (``dataset.toml``,
the command line, JSON); inside, :func:`setup_named` turns one into a :class:`Setup` that knows the
algebra, so no module compares the strings.

* eye-in-hand: the camera is mounted on the gripper (``T_cam2gripper``), the target held by the base
  (``T_target2base``); the carrier ``T_mount2holder`` is ``T_gripper2base``.
* eye-to-hand: the camera is mounted on the base (``T_cam2base``), the target held by the gripper
  (``T_target2gripper``); the carrier is ``T_gripper2base⁻¹``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .transforms import invert_transforms
from .validation import Array


@dataclass(frozen=True)
class Setup:
    """One of the two setups; see the module docstring.

    Attributes
    ----------
    name : str
        ``"eye_in_hand"`` or ``"eye_to_hand"``, the public spelling.
    mount : str
        The frame the camera is fixed in: ``"gripper"`` or ``"base"`` (OpenCV's ``T_cam2mount``).
    holder : str
        The frame the target is fixed in: ``"base"`` or ``"gripper"`` (``T_target2holder``).
    """

    name: str
    mount: str
    holder: str

    @property
    def label(self) -> str:
        """The name as a reader spells it: ``"eye-in-hand"``."""
        return self.name.replace("_", "-")

    @property
    def camera_on_gripper(self) -> bool:
        """Whether the camera moves with the gripper (eye-in-hand)."""
        return self.mount == "gripper"

    @property
    def hand_eye_names(self) -> tuple[str, str]:
        """The hand-eye transform's names, the answer first: ``("T_cam2gripper", "T_gripper2cam")`` or ``("T_cam2base", "T_base2cam")``."""
        return f"T_cam2{self.mount}", f"T_{self.mount}2cam"

    @property
    def touch_possible(self) -> bool:
        """Whether the paper's touch applies: the tool tip can be jogged onto the target's origin only when the
        target is fixed in the base frame (eye-in-hand), giving that origin in base coordinates."""
        return self.holder == "base"

    @property
    def other(self) -> Setup:
        """The other setup."""
        return EYE_TO_HAND if self.camera_on_gripper else EYE_IN_HAND

    def carriers(self, Ts_gripper2base: ArrayLike) -> Array:
        """The motion carrying the camera relative to the target, ``T_mount2holder`` per view.

        Parameters
        ----------
        Ts_gripper2base : array_like, shape (n, 4, 4)
            Gripper poses, already checked.

        Returns
        -------
        ndarray, shape (n, 4, 4)
            ``Ts_gripper2base`` (eye-in-hand) or their inverses (eye-to-hand).
        """
        Gs = np.asarray(Ts_gripper2base, dtype=float)
        return Gs if self.camera_on_gripper else invert_transforms(Gs)

    def targets_in_holder(self, *, Ts_gripper2base: ArrayLike, T_cam2mount: ArrayLike, Ts_target2cam: ArrayLike) -> Array:
        """The target in the frame that holds it, one per view: ``T_mount2holder_i · T_cam2mount · T_target2cam_i``.

        Parameters
        ----------
        Ts_gripper2base : array_like, shape (n, 4, 4)
        T_cam2mount : array_like, shape (4, 4)
            Camera → gripper (eye-in-hand) or camera → base (eye-to-hand).
        Ts_target2cam : array_like, shape (n, 4, 4)

        Returns
        -------
        ndarray, shape (n, 4, 4)
            ``T_target2base`` (eye-in-hand) or ``T_target2gripper`` (eye-to-hand) per view.
        """
        return self.carriers(Ts_gripper2base) @ np.asarray(T_cam2mount, dtype=float) @ np.asarray(Ts_target2cam, dtype=float)

    def predicted_target2cam(self, *, Ts_gripper2base: ArrayLike, T_cam2mount: ArrayLike, T_target2holder: ArrayLike) -> Array:
        """Target → camera predicted from the robot poses alone: ``T_cam2mount⁻¹ · T_mount2holder_i⁻¹ · T_target2holder``.

        Parameters
        ----------
        Ts_gripper2base : array_like, shape (n, 4, 4)
        T_cam2mount, T_target2holder : array_like, shape (4, 4)

        Returns
        -------
        ndarray, shape (n, 4, 4)
            ``T_target2cam`` per view.
        """
        T_mount2cam = invert_transforms(np.asarray(T_cam2mount, dtype=float)[None])[0]
        return T_mount2cam @ invert_transforms(self.carriers(Ts_gripper2base)) @ np.asarray(T_target2holder, dtype=float)

    def cameras_in_base(self, *, Ts_gripper2base: ArrayLike, T_cam2mount: ArrayLike) -> Array:
        """``T_cam2base`` per view, shape (n, 4, 4): ``T_gripper2base_i · T_cam2gripper`` or the fixed ``T_cam2base``."""
        Gs, T = np.asarray(Ts_gripper2base, dtype=float), np.asarray(T_cam2mount, dtype=float)
        return Gs @ T if self.camera_on_gripper else np.broadcast_to(T, Gs.shape).copy()

    def targets_in_base(self, *, Ts_gripper2base: ArrayLike, T_target2holder: ArrayLike) -> Array:
        """``T_target2base`` per view, shape (n, 4, 4): the fixed ``T_target2base`` or ``T_gripper2base_i · T_target2gripper``."""
        Gs, T = np.asarray(Ts_gripper2base, dtype=float), np.asarray(T_target2holder, dtype=float)
        return np.broadcast_to(T, Gs.shape).copy() if self.camera_on_gripper else Gs @ T


EYE_IN_HAND = Setup(name="eye_in_hand", mount="gripper", holder="base")
EYE_TO_HAND = Setup(name="eye_to_hand", mount="base", holder="gripper")
#: The public spellings, in the order the package lists them.
SETUPS = (EYE_IN_HAND.name, EYE_TO_HAND.name)


def setup_named(setup: str | Setup, argument: str = "setup") -> Setup:
    """The :class:`Setup` spelled `setup` (a :class:`Setup` passes through).

    Parameters
    ----------
    setup : {"eye_in_hand", "eye_to_hand"} or Setup
        The public spelling (``dataset.toml``, the command line, JSON) or a setup object.
    argument : str
        The name of the caller's argument, quoted in a refusal (``"--setup"``, ``"setup"``).

    Returns
    -------
    Setup
        :data:`EYE_IN_HAND` or :data:`EYE_TO_HAND`.

    Raises
    ------
    ValueError
        Naming `argument`, when `setup` is neither spelling.
    """
    if isinstance(setup, Setup):
        return setup
    for s in (EYE_IN_HAND, EYE_TO_HAND):
        if setup == s.name:
            return s
    raise ValueError(f"`{argument}`: expected one of {SETUPS}, got {setup!r}")


__all__ = ["EYE_IN_HAND", "EYE_TO_HAND", "SETUPS", "Setup", "setup_named"]
