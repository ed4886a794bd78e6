"""devices/frog."""
