"""Error text for unknown names (analyses, devices, benchmark cases) with close matches."""

from __future__ import annotations

import difflib
from collections.abc import Sequence


def unknown_name_message(kind: str, name: str, known: Sequence[str]) -> str:
    """'unknown <kind> NAME.' with up to three close matches and the full list."""
    close = difflib.get_close_matches(name, list(known), n=3, cutoff=0.5)
    hint = f" Did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    listing = ", ".join(known) if known else "(none yet)"
    return f"unknown {kind} {name!r}.{hint} Available: {listing}."
