"""`replay_run` (kept here for the report's callers; it lives in `ncrrt.stored`)."""

from __future__ import annotations

from ..stored import replay_run

__all__ = ["replay_run"]
