"""Frozen, cited parameter dataclasses, one module per device (bottom layer)."""
