"""devices/softgripper."""
