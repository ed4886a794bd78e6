"""Shared test set-up: this folder on ``sys.path`` so test modules import ``analysis_runs``."""
