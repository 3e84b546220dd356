"""The full model's parameters by name: the groups of θ, where they sit in θ and in a view's block, and the named results.

:class:`ParameterLayout` is the one place that knows the offsets: θ = (X, the board, every view's position and
orientation corrections, the intrinsics) in :data:`GROUPS`' order, and each view's compact block (the shared
groups, then the view's own) in which :class:`~handeye.calibration.full_model.model._Model` differentiates.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ...core.validation import Array
from ..levenberg_marquardt import BlockNormalEquations  # noqa: F401  (re-exported: the full model's named result)

#: The intrinsics the full model can estimate, in the order of ``FullModelPriors.intrinsics_sigma``.
INTRINSICS = ("fx", "fy", "cx", "cy", "k1")


@dataclass(frozen=True)
class ParameterGroup:
    """One named group of the full model's parameters.

    Attributes
    ----------
    name : str
        How the layout and its callers address the group.
    size : int
        Its numbers (per view for a per-view group).
    per_view : bool
        One copy per view (the view's own parameters) instead of one shared by every view.
    source : str or None
        The noise source (:data:`~handeye.calibration.full_model.priors.SOURCES`) whose unit Gaussian prior the
        group carries (its numbers are whitened: the correction is σ·z); None for the parameters without a prior
        (X, the board).
    """

    name: str
    size: int
    per_view: bool = False
    source: str | None = None


#: The full vector θ's groups, in its order: X (rad: R_X = exp(δθ_X)·R_X0; mm), the board pose B = ``T_target2base``
#: (the same), each view's whitened position and orientation corrections z_p, z_ω (all views' z_p, then all views'
#: z_ω) and the whitened intrinsics z_κ (:data:`INTRINSICS`).  Adding a parameter is one entry here (plus its
#: Jacobian columns in :meth:`~handeye.calibration.full_model.model._Model._blocks`).
GROUPS = (ParameterGroup("x_rotation", 3), ParameterGroup("x_translation", 3),
          ParameterGroup("board_rotation", 3), ParameterGroup("board_translation", 3),
          ParameterGroup("position", 3, per_view=True, source="repeatability"),
          ParameterGroup("orientation", 3, per_view=True, source="jitter"),
          ParameterGroup("intrinsics", len(INTRINSICS), source="intrinsics"))


@dataclass(frozen=True)
class ParameterLayout:
    """Where each named parameter group of the full model sits, in the full vector θ and in a view's block.

    Two orders: the full vector θ (:data:`GROUPS`' order, a per-view group's views one after the other) and
    a view's compact block — the shared groups (X, board, intrinsics: ``n_shared`` columns) then that view's
    own (``n_own``) — in which each view's corner residuals are differentiated (:meth:`~handeye.calibration.full_model.model._Model._blocks`).

    Attributes
    ----------
    n_views : int
        The views n.
    groups : tuple of ParameterGroup
        The groups, in the full vector's order.
    """

    n_views: int
    groups: tuple[ParameterGroup, ...] = GROUPS

    def __post_init__(self) -> None:
        if isinstance(self.n_views, bool) or not isinstance(self.n_views, (int, np.integer)) or self.n_views < 0:
            raise ValueError(f"`n_views`: expected a whole number ≥ 0, got {self.n_views!r}")
        names = [g.name for g in self.groups]
        if len(set(names)) != len(names):
            raise ValueError(f"`groups`: expected distinct names, got {names}")
        # the offsets, computed once (LM asks for them at every step): θ's slices, then the block's
        theta, start = {}, 0
        for g in self.groups:
            theta[g.name] = slice(start, start + g.size * (self.n_views if g.per_view else 1))
            start = theta[g.name].stop
        block, k = {}, 0
        for g in self.shared + self.own:
            block[g.name] = slice(k, k + g.size)
            k += g.size
        object.__setattr__(self, "_theta", theta)
        object.__setattr__(self, "_block", block)

    def _known(self, name: str) -> str:
        if name not in self._theta:
            raise ValueError(f"`name`: expected one of {', '.join(g.name for g in self.groups)}, got {name!r}")
        return name

    def group(self, name: str) -> ParameterGroup:
        return self.groups[list(self._theta).index(self._known(name))]

    @property
    def size(self) -> int:
        """The length of θ."""
        return self.slice(self.groups[-1].name).stop if self.groups else 0

    def slice(self, name: str) -> slice:
        """The group's entries of θ (a per-view group: every view's, view by view)."""
        return self._theta[self._known(name)]

    def span(self, first: str, last: str) -> slice:
        """The entries of θ from group `first` to group `last` inclusive (e.g. X: ``span("x_rotation", "x_translation")``)."""
        return slice(self.slice(first).start, self.slice(last).stop)

    def indices(self, name: str) -> Array:
        """The group's indices in θ: shape (size,) for a shared group, (n, size) for a per-view one (row i: view i's)."""
        g, sl = self.group(name), self.slice(name)
        idx = np.arange(sl.start, sl.stop)
        return idx.reshape(self.n_views, g.size) if g.per_view else idx

    @property
    def shared(self) -> tuple[ParameterGroup, ...]:
        return tuple(g for g in self.groups if not g.per_view)

    @property
    def own(self) -> tuple[ParameterGroup, ...]:
        return tuple(g for g in self.groups if g.per_view)

    @property
    def n_shared(self) -> int:
        """The shared parameters (≤ 17: X, the board, the intrinsics)."""
        return sum(g.size for g in self.shared)

    @property
    def n_own(self) -> int:
        """Each view's own parameters (6: δp_i, δω_i)."""
        return sum(g.size for g in self.own)

    def block_slice(self, name: str) -> slice:
        """The group's columns in a view's compact block (shared groups first, then the view's own)."""
        return self._block[self._known(name)]

    def own_slice(self, name: str) -> slice:
        """A per-view group's entries among a view's own parameters (the block's last ``n_own`` columns)."""
        sl = self.block_slice(name)
        return slice(sl.start - self.n_shared, sl.stop - self.n_shared)

    @cached_property
    def shared_index(self) -> Array:
        """θ's indices of the shared parameters in block order, shape (n_shared,) (read-only)."""
        return _read_only(np.concatenate([self.indices(g.name) for g in self.shared]).astype(int))

    @cached_property
    def own_index(self) -> Array:
        """θ's indices of each view's own parameters in block order, shape (n, n_own) (read-only)."""
        return _read_only(np.hstack([self.indices(g.name) for g in self.own]).reshape(self.n_views, self.n_own).astype(int))

    @cached_property
    def block_index(self) -> Array:
        """θ's index of every column of each view's block, shape (n, n_shared + n_own) (read-only)."""
        return _read_only(np.hstack([np.tile(self.shared_index, (self.n_views, 1)), self.own_index]))

    @cached_property
    def prior_index(self) -> Array:
        """θ's indices of the parameters with a unit prior (the whitened nuisances), in θ's order (read-only)."""
        return _read_only(np.concatenate([np.ravel(self.indices(g.name)) for g in self.groups if g.source is not None]).astype(int))

    def split(self, theta: ArrayLike) -> dict[str, Array]:
        """θ by group name: shape (size,) for a shared group, (n, size) for a per-view one (copies)."""
        th = np.asarray(theta, dtype=float)
        if th.shape != (self.size,):
            raise ValueError(f"`theta`: expected shape ({self.size},), got {th.shape}")
        return {g.name: th[self.slice(g.name)].reshape((self.n_views, g.size) if g.per_view else (g.size,)).copy() for g in self.groups}

    def join(self, parts: dict[str, ArrayLike]) -> Array:
        """θ from every group's values (the inverse of :meth:`split`)."""
        if set(parts) != {g.name for g in self.groups}:
            raise ValueError(f"`parts`: expected the groups {', '.join(g.name for g in self.groups)}, got {', '.join(parts)}")
        th = np.empty(self.size)
        for g in self.groups:
            v = np.asarray(parts[g.name], dtype=float)
            shape = (self.n_views, g.size) if g.per_view else (g.size,)
            if v.shape != shape:
                raise ValueError(f"`parts[{g.name!r}]`: expected shape {shape}, got {v.shape}")
            th[self.slice(g.name)] = v.ravel()
        return th


def _read_only(a: Array) -> Array:
    a.setflags(write=False)
    return a


class ChainState(NamedTuple):
    """The chain a full parameter vector means (:meth:`~handeye.calibration.full_model.model._Model.poses`)."""

    T_gripper2cam: Array  #: (4, 4), X
    T_target2base: Array  #: (4, 4), the board B
    position_corrections_mm: Array  #: (n, 3), δp, base frame
    rotation_corrections_rad: Array  #: (n, 3), δω, gripper side
    intrinsics: Array  #: (5,), κ in the order of INTRINSICS


class ViewBlocks(NamedTuple):
    """Each view's whitened corner residuals and their derivatives in compact form (:meth:`~handeye.calibration.full_model.model._Model._blocks`)."""

    residuals: Array  #: (n, 2m), zeros where there is no data
    jacobian: Array  #: (n, 2m, n_shared + n_own), columns in :meth:`ParameterLayout.block_slice` order
    columns: Array  #: (n, n_shared + n_own), θ's index of each column (:attr:`ParameterLayout.block_index`)


class DenseNormalEquations(NamedTuple):
    """JᵀJ, Jᵀr over the free parameters and rᵀr (:meth:`~handeye.calibration.full_model.model._Model.normal_equations`)."""

    H: Array
    g: Array
    cost: float


__all__ = ["BlockNormalEquations", "ChainState", "DenseNormalEquations", "GROUPS", "INTRINSICS", "ParameterGroup", "ParameterLayout",
           "ViewBlocks"]
