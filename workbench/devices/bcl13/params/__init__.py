"""devices/bcl13/params."""
