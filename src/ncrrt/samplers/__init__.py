"""The sampler registry: every target draw by name.

Built-in samplers live one per module beside this file and are imported (and their
compiled entry points loaded) only when a planner uses them. A new built-in sampler is
its own module plus one line in `_BUILTIN`; a user's is `register_sampler(Sampler(...))`.
"""

from __future__ import annotations

import importlib

from ..errors import InputError
from .base import Sampler

__all__ = ["Sampler", "get_sampler", "register_sampler", "samplers"]

# name -> module (relative to this package)
_BUILTIN = {
    "uniform": "uniform",
    "goal": "goal",
    "goal-zoom": "goal_zoom",
    "narrow-cluster": "narrow_cluster",
    "narrow-map": "narrow_map",
    "bridge": "bridge",
    "gaussian": "gaussian",
    "obstacle-based": "obstacle_based",
    "goal-zoom-msl": "goal_zoom_msl",
    "bridge-map": "bridge_map",
}
_REGISTRY: dict[str, Sampler] = {}


def get_sampler(name: str | Sampler) -> Sampler:
    """The sampler registered as `name` (a `Sampler` is returned as it is)."""
    if isinstance(name, Sampler):
        return name
    s = _REGISTRY.get(name)
    if s is not None:
        return s
    mod = _BUILTIN.get(name)
    if mod is None:
        known = ", ".join(sorted({*_BUILTIN, *_REGISTRY}))
        raise InputError(f"unknown sampler {name!r}; known samplers: {known}")
    s = importlib.import_module(f"{__name__}.{mod}").SAMPLER
    _REGISTRY.setdefault(name, s)
    return _REGISTRY[name]


def register_sampler(sampler: Sampler, *, replace: bool = False) -> Sampler:
    """Add `sampler` to the registry, so a `Slot` can name it."""
    if not isinstance(sampler, Sampler):
        raise InputError("register_sampler takes a Sampler")
    if not replace and (sampler.name in _REGISTRY or sampler.name in _BUILTIN):
        raise InputError(f"a sampler named {sampler.name!r} exists; pass replace=True")
    _REGISTRY[sampler.name] = sampler
    return sampler


def samplers() -> dict[str, Sampler]:
    """Every sampler by name (built-ins imported)."""
    for name in _BUILTIN:
        get_sampler(name)
    return dict(_REGISTRY)
