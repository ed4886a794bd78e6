"""devices/frog/rigs."""
