"""devices/ffa_hand/params."""
