"""devices/softdelta/params."""
