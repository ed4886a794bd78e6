"""devices/haptic_hand."""
