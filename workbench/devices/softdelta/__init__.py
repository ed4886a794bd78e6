"""devices/softdelta."""
