"""Layer: grippers (see DESIGN.md)."""
