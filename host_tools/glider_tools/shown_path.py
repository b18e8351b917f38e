"""A file path as an error message shows it: on one line. A path is what the user typed (a
scenario's `vehicle`, a campaign's `base`, a command-line argument), and a control character in
it (a newline pasted into a TOML string) would split the one-line message every loader promises;
such a path is shown quoted, with its escapes, as Python writes it."""
from __future__ import annotations

from pathlib import Path


def shown_path(path: str | Path) -> str:
    s = str(path)
    return s if s.isprintable() else repr(s)
