"""The mutation runner is opt-in (`python tests/mutations/run.py`), not part of the suite."""

collect_ignore = ["run.py"]
