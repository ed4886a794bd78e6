"""devices/bcl13/systems."""
