"""devices/bcl13/rigs."""
