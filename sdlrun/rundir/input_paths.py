"""Files named inside an input directory (pairs.csv, frames.csv): confined to that directory.

A table that names ``/etc/passwd`` or ``../../secret.png`` is refused unless the user allows it
(``--allow-absolute-paths``), so an evaluation reads only what the directory holds.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["confined_file"]


def confined_file(root: Path, value: str, allow_absolute: bool, where: str = "the directory"
                  ) -> tuple[Path | None, str | None]:
    """The file ``value`` names relative to ``root``: (path, None), or (None, why) when it is
    absolute or leaves ``root`` (both allowed with ``allow_absolute``) or is not a file."""
    p = Path(value)
    if p.is_absolute() and not allow_absolute:
        return None, "absolute path (allowed with --allow-absolute-paths)"
    full = (p if p.is_absolute() else root / p).resolve()
    if not allow_absolute and not full.is_relative_to(Path(root).resolve()):
        return None, f"leaves {where} (allowed with --allow-absolute-paths)"
    if not full.is_file():
        return None, "file not found"
    return full, None
