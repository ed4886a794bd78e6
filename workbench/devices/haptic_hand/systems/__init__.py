"""devices/haptic_hand/systems."""
