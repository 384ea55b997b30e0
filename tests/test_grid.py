"""nopath.cspace.grid: cells, centres, wrap-around, limits, memory refusal."""

import numpy as np
import pytest

from nopath.cspace import grid as grid_module
from nopath.cspace.grid import Grid
from nopath.exceptions import ConfigurationError, GridTooLargeError

PI = np.pi


def _grid(cells=(8, 5), wraps=(True, False)):
    lower = tuple(-PI if w else -1.0 for w in wraps)
    upper = tuple(PI if w else 2.0 for w in wraps)
    return Grid(tuple(f"j{i}" for i in range(len(cells))), lower, upper, tuple(cells), tuple(wraps))


def test_shape_size_step():
    g = _grid()
    assert g.ndim == 2 and g.shape == (8, 5) and g.size == 40
    assert np.allclose(g.step, [2 * PI / 8, 3.0 / 5])
    assert g.memory_bytes(2.5) == 100


def test_cell_of_wraps_around_and_respects_limits():
    g = _grid()
    assert g.cell_of([-PI, -1.0]) == (0, 0)
    assert g.cell_of([PI - 1e-9, 2.0]) == (7, 4)  # the upper limit belongs to the last cell
    assert g.cell_of([PI + 0.1, 0.0]) == g.cell_of([-PI + 0.1, 0.0]) == (0, 1)
    assert g.cell_of([3 * PI - 0.1, 0.5]) == (7, 2)  # any angle, reduced to [-pi, pi)
    with pytest.raises(ConfigurationError) as err:
        g.cell_of([0.0, 2.5], label="goal")
    e = err.value
    assert (e.which, e.joint, e.value, e.limits) == ("goal", "j1", 2.5, (-1.0, 2.0))
    with pytest.raises(ConfigurationError) as err:
        g.cell_of([np.nan, 0.0], label="start")
    assert (err.value.which, err.value.joint, err.value.limits) == ("start", "j0", None)
    with pytest.raises(ConfigurationError) as err:
        g.cell_of([0.0, 0.0, 0.0], label="start")
    assert err.value.which == "start" and err.value.joint is None


def test_ravel_unravel_round_trip_and_centres():
    g = _grid((4, 3, 5), (True, False, True))
    flat = np.arange(g.size)
    idx = g.unravel(flat)
    assert idx.shape == (g.size, 3)
    assert np.array_equal(idx, np.argwhere(np.ones(g.shape, dtype=bool)))  # row-major
    assert np.array_equal(g.ravel(idx), flat)
    centres = g.centres(idx)
    assert np.allclose(centres, np.asarray(g.lower) + (idx + 0.5) * g.step)
    assert [tuple(g.cell_of(c)) for c in centres[::7]] == [tuple(i) for i in idx[::7]]
    for axis, values in enumerate(g.centre_axes()):
        assert np.allclose(values, np.unique(centres[:, axis]))


def test_densify_steps_half_a_cell_and_wraps_the_short_way():
    g = _grid((8, 5), (True, False))
    path = np.array([[PI - 0.1, -0.5], [-PI + 0.1, 1.5]])
    pts = g.densify(path)
    assert np.allclose(pts[0], path[0]) and np.allclose(pts[-1], path[1])
    d = np.diff(pts, axis=0)
    d[:, 0] = (d[:, 0] + PI) % (2 * PI) - PI
    assert np.all(np.abs(d) <= 0.5 * g.step + 1e-12)
    assert np.all(np.abs(d[:, 0]) < 0.2 + 1e-12)  # across the seam, not the long way round
    assert np.all((pts[:, 0] >= -PI) & (pts[:, 0] < PI))


def test_neighbour_offsets_and_shift_with_wraparound():
    g = _grid((4, 3), (True, False))
    offs = g.neighbour_offsets()
    assert offs.shape == (8, 2) and not np.any(np.all(offs == 0, axis=1))
    out, valid = g.shift(np.array([[3, 2], [0, 0]]), np.array([1, 1]))
    assert out[0].tolist() == [0, 3] and not valid[0]  # wraps on axis 0, leaves axis 1
    out, valid = g.shift(np.array([[0, 1]]), np.array([-1, 1]))
    assert out[0].tolist() == [3, 2] and valid[0]


def test_check_fits_refuses_a_grid_too_large(monkeypatch):
    monkeypatch.setattr(grid_module, "available_memory_bytes", lambda: 1000)
    g = _grid((10, 10), (False, False))
    g.check_fits(7.9)  # 790 bytes fit in 80% of 1000
    with pytest.raises(GridTooLargeError, match="10x10"):
        g.check_fits(8.1, what="test bitmap")


def test_invalid_grids_are_refused():
    with pytest.raises(ValueError, match="at least 3 cells"):
        _grid((2, 4), (True, False))
    with pytest.raises(ValueError, match="must exceed"):
        Grid(("a",), (1.0,), (1.0,), (4,), (False,))
    with pytest.raises(ValueError, match="positive integer"):
        Grid(("a",), (0.0,), (1.0,), (0,), (False,))
    with pytest.raises(ValueError, match="entries"):
        Grid(("a", "b"), (0.0,), (1.0,), (4,), (False,))
