"""devices/softdelta/rigs."""
