"""devices/softhandler/rigs."""
