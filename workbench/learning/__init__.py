"""Layer: learning (see DESIGN.md)."""
