"""nopath.bench.certified: a feasible row certifies the race's path (or the detector's), and says whose."""

from nopath.bench.certified import FEASIBLE_SCENES, _path_row, task_certified


def test_a_feasible_row_runs_the_certified_race():
    (row,) = task_certified("longway3", 30.0)
    assert row["verdict"] == "feasible" and row["race_verdict"] == "feasible"
    assert row["race_certified"] is True and row["race_certified_side"] in ("rrt_connect", "nopath")
    assert row["race_distance_queries"] > 0 and row["race_s"] >= row["race_certify_s"] >= 0
    certified, whose, widths, queries, _ = _path_row(row)
    assert certified and whose.startswith("race (") and len(widths) == 3 and queries == row["race_distance_queries"]


def test_an_infeasible_row_runs_no_race():
    (row,) = task_certified("two_link_torus", 10.0)
    assert "race_verdict" not in row and "two_link_torus" not in FEASIBLE_SCENES


def _row(race: bool, detector: bool) -> dict:
    return {"race_certified": race, "race_certified_side": "rrt_connect" if race else None,
            "race_finest_cell_width": [0.1], "race_distance_queries": 7, "race_s": 2.0,
            "certified": detector, "finest_cell_width": [0.2], "distance_queries": 9, "certified_s": 3.0}


def test_the_row_takes_the_race_first_then_the_detector():
    assert _path_row(_row(True, True)) == (True, "race (RRT-Connect)", [0.1], 7, 2.0)
    assert _path_row(_row(False, True)) == (True, "detector", [0.2], 9, 3.0)
    assert _path_row(_row(False, False))[:2] == (False, "none")
