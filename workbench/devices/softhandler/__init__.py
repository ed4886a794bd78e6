"""devices/softhandler."""
