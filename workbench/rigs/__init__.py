"""Layer: rigs (see DESIGN.md)."""
