"""devices/ffa_hand/systems."""
