"""The sampler registry: every target draw by name.

Built-in samplers live one per module beside this file and are imported (and their
compiled entry points loaded) only when a planner uses them. A new built-in sampler is
its own module plus one line in `_BUILTIN`; a user's is `register_sampler(Sampler(...))`.
"""

from __future__ import annotations

from ..registry import Registry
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
    "informed": "informed",
}
_SAMPLERS: Registry[Sampler] = Registry("sampler", Sampler, __name__, "SAMPLER", _BUILTIN)


def get_sampler(name: str | Sampler) -> Sampler:
    """The sampler registered as `name` (a `Sampler` is returned as it is)."""
    return _SAMPLERS.get(name)


def register_sampler(sampler: Sampler, *, replace: bool = False) -> Sampler:
    """Add `sampler` to the registry, so a `Slot` can name it."""
    return _SAMPLERS.register(sampler, replace=replace)


def samplers() -> dict[str, Sampler]:
    """Every sampler by name (built-ins imported)."""
    return _SAMPLERS.all()
