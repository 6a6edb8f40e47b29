"""``--objects name,…``: which objects and colliders of a bake an export writes."""

from __future__ import annotations

from ressort.errors import ParameterError


def _listing(names: list[str]) -> str:
    return ", ".join(repr(n) for n in names) if names else "none"


def select(objects: list[str], colliders: list[str], text: str | None) -> tuple[list[str], list[str], bool]:
    """``(objects, colliders, explicit)``: the names ``text`` selects (comma-separated, in the bake's order),
    everything when ``text`` is None. An unknown name is a ParameterError that lists the valid ones."""
    if text is None:
        return list(objects), list(colliders), False
    wanted = [part.strip() for part in text.split(",") if part.strip()]
    if not wanted:
        raise ParameterError(
            f"--objects {text!r} names nothing; objects: {_listing(objects)}; colliders: {_listing(colliders)}"
        )
    unknown = [name for name in wanted if name not in objects and name not in colliders]
    if unknown:
        raise ParameterError(
            f"--objects: no object or collider named {_listing(unknown)}; "
            f"objects: {_listing(objects)}; colliders: {_listing(colliders)}"
        )
    chosen = set(wanted)
    return [n for n in objects if n in chosen], [n for n in colliders if n in chosen], True
