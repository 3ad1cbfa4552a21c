"""The one-line notice `ncrrt plan` gives on a terminal while a first run compiles."""

from __future__ import annotations

import io
import time

from ncrrt.cli import COMPILE_NOTICE, notice_if_slow


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_slow_block_on_a_terminal_gets_the_notice_once():
    out = Terminal()
    with notice_if_slow("compiling", after=0.05, stream=out):
        time.sleep(0.4)
    assert out.getvalue() == "compiling\n"


def test_a_fast_block_gets_no_notice():
    out = Terminal()
    with notice_if_slow("compiling", after=0.3, stream=out):
        pass
    time.sleep(0.5)  # the cancelled timer must not fire later
    assert out.getvalue() == ""


def test_no_notice_when_the_stream_is_not_a_terminal():
    out = io.StringIO()  # a pipe, a file, pytest's capture
    with notice_if_slow("compiling", after=0.0, stream=out):
        time.sleep(0.2)
    assert out.getvalue() == ""


def test_the_notice_is_one_line_that_says_it_is_a_first_run():
    assert "\n" not in COMPILE_NOTICE and "first run" in COMPILE_NOTICE
