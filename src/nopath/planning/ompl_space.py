"""OMPL state spaces and validity checking that match nopath's bitmap.

Each active joint becomes one subspace of a ``CompoundStateSpace``: ``SO2`` for a
joint without limits (it wraps over ``[-pi, pi)``, as the bitmap does) and a
one-dimensional ``RealVector`` with the joint's bounds otherwise. The motion
validator checks segments every half cell: OMPL's own at a fraction of the space's
extent (half the smallest cell width over the joints, and in practice several times
finer, as OMPL sums extents over subspaces), or, given a sphere cover, a
:class:`~nopath.planning.motion_validator.BatchMotionValidator` at half a cell on every
joint, the points of the race's final check; either way RRT-Connect never steps over a
cell the bitmap would see.

:class:`BitmapValidityChecker` checks states with the scene's Pinocchio/coal model.
A state is rarely a cell centre, so its result never enters the bitmap as the
result of a cell; instead, a state found in collision names its cell, and the
detector checks that cell's centre next, ahead of random samples
(:class:`~nopath.proof.sampling.CobstacleSampler` ``hints``). This keeps the resolution
guarantee: every cell's state comes from a check of its own centre.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from nopath.model.collision import LinkwiseChecker
from nopath.cspace.grid import Grid
from nopath.planning.motion_validator import BatchMotionValidator
from nopath.planning.sphere_cover import SphereCover

__all__ = ["BitmapValidityChecker", "JointSpace"]


class JointSpace:
    """The OMPL state space of a grid's active joints, with array conversions.

    Args:
        grid: The bitmap grid; its bounds and wrap-around define the space.
    """

    def __init__(self, grid: Grid):
        self.grid = grid
        self.space = ob.CompoundStateSpace()
        self._subspaces: list[ob.StateSpace] = []  # keep the Python objects alive beside the compound
        for name, lo, hi, wraps in zip(grid.names, grid.lower, grid.upper, grid.wraps):
            if wraps:
                sub = ob.SO2StateSpace()
            else:
                sub = ob.RealVectorStateSpace(1)
                bounds = ob.RealVectorBounds(1)
                bounds.setLow(float(lo))
                bounds.setHigh(float(hi))
                sub.setBounds(bounds)
            sub.setName(name)
            self._subspaces.append(sub)
            self.space.addSubspace(sub, 1.0)
        self._wraps = tuple(grid.wraps)
        self._lower = np.asarray(grid.lower)
        self._step = grid.step
        self._shape = np.asarray(grid.shape)
        self._strides = np.array([int(np.prod(grid.shape[i + 1:])) for i in range(grid.ndim)], dtype=np.int64)

    # -- conversions --------------------------------------------------------------------------
    def to_array(self, state: ob.State) -> np.ndarray:
        """Joint values (rad / m, active-joint order) of an OMPL state."""
        return np.array([state[i].value if w else state[i][0] for i, w in enumerate(self._wraps)])

    def fill(self, state: ob.State, values: Sequence[float] | np.ndarray) -> ob.State:
        """Write joint values (rad / m) into an OMPL state; wrapping joints go to ``[-pi, pi)``."""
        for i, (v, w) in enumerate(zip(values, self._wraps)):
            if w:
                state[i].value = float((v + np.pi) % (2 * np.pi) - np.pi)
            else:
                state[i][0] = float(v)
        return state

    def cell_index(self, values: np.ndarray) -> int:
        """Flat bitmap index of the cell that holds ``values`` (clamped into the grid)."""
        k = np.floor((values - self._lower) / self._step).astype(np.int64)
        k = np.where(self._wraps, np.mod(k, self._shape), np.clip(k, 0, self._shape - 1))
        return int(k @ self._strides)

    # -- OMPL objects -------------------------------------------------------------------------
    def space_information(self, checker: LinkwiseChecker,
                          on_collision: Callable[[int], None] | None = None, cover: SphereCover | None = None,
                          ) -> tuple[ob.SpaceInformation, "BitmapValidityChecker"]:
        """A set-up ``SpaceInformation`` with a :class:`BitmapValidityChecker`.

        Args:
            checker: Collision checker of the scene.
            on_collision: Called with the flat cell index of every state found in collision.
            cover: The checker's sphere cover: motions are then checked by a
                :class:`~nopath.planning.motion_validator.BatchMotionValidator` (every half
                cell, one call per motion); without it, by OMPL's own validator, one
                callback per state at :meth:`motion_resolution`.

        Returns:
            ``(si, validity)``. Keep ``validity`` referenced as long as ``si`` is used:
            OMPL holds the C++ side only (``validity.motions`` holds the motion validator).
        """
        si = ob.SpaceInformation(self.space)
        validity = BitmapValidityChecker(si, self, checker, on_collision)
        si.setStateValidityChecker(validity)
        si.setStateValidityCheckingResolution(self.motion_resolution())
        if cover is not None:
            validity.motions = BatchMotionValidator(si, self.to_array, self.cell_index, checker, cover,
                                                    0.5 * np.asarray(self._step, dtype=float),
                                                    np.asarray(self._wraps, dtype=bool), on_collision)
            si.setMotionValidator(validity.motions)
        si.setup()
        return si, validity

    def simple_setup(self, si: ob.SpaceInformation, start: Sequence[float] | np.ndarray,
                     goal: Sequence[float] | np.ndarray) -> og.SimpleSetup:
        """A ``SimpleSetup`` on ``si`` with the start and goal configurations (rad / m) set.

        ``setStartAndGoalStates`` copies the states, so none has to outlive this call.
        """
        ss = og.SimpleSetup(si)
        s, g = si.allocState(), si.allocState()
        self.fill(s, start)
        self.fill(g, goal)
        ss.setStartAndGoalStates(s, g)
        return ss

    def motion_resolution(self) -> float:
        """Segment-check step as a fraction of the space's extent: half the smallest cell."""
        return float(0.5 * np.min(self._step) / self.space.getMaximumExtent())

    def path_from_array(self, si: ob.SpaceInformation, configs: np.ndarray) -> og.PathGeometric:
        """An OMPL path through the given configurations."""
        path = og.PathGeometric(si)
        state = si.allocState()
        for c in configs:
            path.append(self.fill(state, c))  # append copies the state
        return path

    def path_to_array(self, path: og.PathGeometric) -> np.ndarray:
        """``(k, n)`` configurations of an OMPL path."""
        return np.array([self.to_array(path.getState(i)) for i in range(path.getStateCount())])

    def densify(self, configs: np.ndarray) -> np.ndarray:
        """Points along a path, every half cell at most (see :meth:`nopath.cspace.grid.Grid.densify`)."""
        return self.grid.densify(configs)


class BitmapValidityChecker(ob.StateValidityChecker):  # type: ignore[misc]  # OMPL ships no stubs: Any
    """OMPL validity checker on the scene's collision model that reports colliding cells.

    Args:
        si: The space information it belongs to.
        space: Conversions between OMPL states and joint values.
        checker: Collision checker of the scene.
        on_collision: Called with the flat cell index of each state in collision.
    """

    def __init__(self, si: ob.SpaceInformation, space: JointSpace, checker: LinkwiseChecker,
                 on_collision: Callable[[int], None] | None = None):
        super().__init__(si)
        self.joint_space = space
        self.checker = checker
        self._on_collision = on_collision
        self.calls = 0
        #: The batch motion validator of the same space information, if any.
        self.motions: BatchMotionValidator | None = None

    @property
    def on_collision(self) -> Callable[[int], None] | None:
        """Called with the flat cell of each colliding state (of the motion validator's too)."""
        return self._on_collision

    @on_collision.setter
    def on_collision(self, value: Callable[[int], None] | None) -> None:
        self._on_collision = value
        if self.motions is not None:
            self.motions.on_collision = value

    def isValid(self, state: ob.State) -> bool:  # noqa: N802 - OMPL's name
        self.calls += 1
        q = self.joint_space.to_array(state)
        if self.motions is not None:  # the sphere cover first, then the exact check of what it flags
            if self.motions.check_points(q[None]) < 0:
                return True
        elif self.checker.is_free(q):
            return True
        if self._on_collision is not None:
            self._on_collision(self.joint_space.cell_index(q))
        return False
