"""devices/softhandler/params."""
