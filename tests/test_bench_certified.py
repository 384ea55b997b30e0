"""nopath.bench.certified: the suite's tiny mode certifies the torus, and says so in its table."""

from nopath.bench.certified import suite_certified
from nopath.bench.plan import PLANS


def test_tiny_mode_certifies_the_torus():
    res = suite_certified(PLANS["tiny"], None)
    run = res.runs[0]
    assert run["scene"] == "two_link_torus" and run["verdict"] == "infeasible"
    assert run["certified"] is True and run["distance_queries"] > 0
    assert "| two_link_torus |" in res.markdown and "| yes |" in res.markdown
