"""``inprofundis sandbox [LEVEL] [--seed S] [--glyphs ...]``: the sandbox (SPEC 4) -- paint
rock and dirt, pour water, open dams -- on a level file or a generated cave."""

from __future__ import annotations

from inprofundis_tui.cli import play


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("sandbox", help=help_text, description=help_text)
    play.add_common(p)


def run(args) -> int:
    return play.run(args, mode="sandbox")
