"""devices/ffa_hand."""
