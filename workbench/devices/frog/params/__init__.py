"""devices/frog/params."""
