"""devices/bcl13."""
