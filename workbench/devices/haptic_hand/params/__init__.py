"""devices/haptic_hand/params."""
