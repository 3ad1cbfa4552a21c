"""``ncrrt arena``: the arguments and the handler live beside the page's writer
(`ncrrt.arena.add_arena_command`), which ``python -m ncrrt.arena`` shares."""

from __future__ import annotations


def add(sub) -> None:
    from ..arena import add_arena_command

    add_arena_command(sub)


def run(args) -> int:
    from ..arena import arena_command

    return arena_command(args)
