"""devices/ffa_hand/rigs."""
