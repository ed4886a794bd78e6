"""devices/frog/systems."""
