"""The family registry: how trees grow, by name (built-ins imported on first use)."""

from __future__ import annotations

import importlib

from ..errors import InputError
from .base import Family

__all__ = ["Family", "families", "get_family", "register_family"]

_BUILTIN = {"rrt": "rrt", "rrt-connect": "connect", "rrt-dd": "dd", "rrt-star": "rrt_star"}
_REGISTRY: dict[str, Family] = {}


def get_family(name: str | Family) -> Family:
    """The family registered as `name` (a `Family` is returned as it is)."""
    if isinstance(name, Family):
        return name
    f = _REGISTRY.get(name)
    if f is not None:
        return f
    mod = _BUILTIN.get(name)
    if mod is None:
        known = ", ".join(sorted({*_BUILTIN, *_REGISTRY}))
        raise InputError(f"unknown family {name!r}; known families: {known}")
    f = importlib.import_module(f"{__name__}.{mod}").FAMILY
    _REGISTRY.setdefault(name, f)
    return _REGISTRY[name]


def register_family(family: Family, *, replace: bool = False) -> Family:
    """Add `family` to the registry, so a `Planner` can name it."""
    if not isinstance(family, Family):
        raise InputError("register_family takes a Family")
    if not replace and (family.name in _REGISTRY or family.name in _BUILTIN):
        raise InputError(f"a family named {family.name!r} exists; pass replace=True")
    _REGISTRY[family.name] = family
    return family


def families() -> dict[str, Family]:
    """Every family by name (built-ins imported)."""
    for name in _BUILTIN:
        get_family(name)
    return dict(_REGISTRY)
