"""devices/softdelta/systems."""
