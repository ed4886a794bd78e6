"""devices/haptic_hand/rigs."""
