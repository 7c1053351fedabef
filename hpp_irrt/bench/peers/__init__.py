"""Peer planner libraries on our problems: OMPL (in our interpreter, in the run's worker
process) and HPP (in its own venv's interpreter, :mod:`.hpp_worker`)."""
