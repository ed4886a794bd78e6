"""Layer: systems (see DESIGN.md)."""
