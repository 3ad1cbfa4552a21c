"""A registry of named parts (planners, families, samplers): built-ins imported on first
use, a user's own added with `register`, an unknown name refused with the nearest one."""

from __future__ import annotations

import difflib
import importlib
from typing import Generic, TypeVar

from .errors import InputError

T = TypeVar("T")


class Registry(Generic[T]):
    """Parts of class `cls` by name. `builtin` maps a built-in's name to the module (in
    `package`) whose attribute `attr` holds it, imported when first asked for."""

    def __init__(
        self, kind: str, cls: type, package: str = "", attr: str = "", builtin=None, plural=""
    ) -> None:
        self.kind = kind
        self.plural = plural or kind + "s"
        self.cls = cls
        self.package = package
        self.attr = attr
        self.builtin: dict[str, str] = dict(builtin or {})
        self.parts: dict[str, T] = {}

    def get(self, name) -> T:
        """The part registered as `name` (a part itself is returned as it is)."""
        if isinstance(name, self.cls):
            return name
        got = self.parts.get(name) if isinstance(name, str) else None
        if got is not None:
            return got
        mod = self.builtin.get(name) if isinstance(name, str) else None
        if mod is None:
            known = [*self.parts, *(n for n in self.builtin if n not in self.parts)]
            near = difflib.get_close_matches(str(name), known, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise InputError(
                f"unknown {self.kind} {name!r}{hint}; known {self.plural}: {', '.join(known)}"
            )
        part = getattr(importlib.import_module(f"{self.package}.{mod}"), self.attr)
        self.parts.setdefault(name, part)
        return self.parts[name]

    def register(self, part: T, *, replace: bool = False) -> T:
        """Add `part` under its name; an existing name needs ``replace=True``."""
        if not isinstance(part, self.cls):
            raise InputError(f"register_{self.kind} takes a {self.cls.__name__}")
        name = part.name
        if not replace and (name in self.parts or name in self.builtin):
            raise InputError(f"a {self.kind} named {name!r} exists; pass replace=True")
        self.parts[name] = part
        return part

    def all(self) -> dict[str, T]:
        """Every part by name (built-ins imported), a copy."""
        for name in self.builtin:
            self.get(name)
        return dict(self.parts)
