"""The family registry: how trees grow, by name (built-ins imported on first use)."""

from __future__ import annotations

from ..registry import Registry
from .base import Family

__all__ = ["Family", "families", "get_family", "register_family"]

_BUILTIN = {"rrt": "rrt", "rrt-connect": "connect", "rrt-dd": "dd", "rrt-star": "rrt_star"}
_BUILTIN["rrt-blossom-connect"] = "blossom_connect"
_FAMILIES: Registry[Family] = Registry(
    "family", Family, __name__, "FAMILY", _BUILTIN, plural="families"
)


def get_family(name: str | Family) -> Family:
    """The family registered as `name` (a `Family` is returned as it is)."""
    return _FAMILIES.get(name)


def register_family(family: Family, *, replace: bool = False) -> Family:
    """Add `family` to the registry, so a `Planner` can name it."""
    return _FAMILIES.register(family, replace=replace)


def families() -> dict[str, Family]:
    """Every family by name (built-ins imported)."""
    return _FAMILIES.all()
