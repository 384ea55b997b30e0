"""Planning integrations: the OMPL state space and planner, the race (Algorithm 6), the oracle and the detector worker process."""
