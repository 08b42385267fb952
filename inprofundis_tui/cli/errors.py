"""User-facing errors of the command line: printed as one line, exit status 2."""

from __future__ import annotations


class CliError(Exception):
    """A bad argument or input; ``str()`` is the message after ``error: ``."""


class UsageError(CliError):
    """An argument the parser rejected."""


def nonneg_int(name: str):
    """An argparse ``type=`` for a whole number >= 0 with a clear message."""

    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise CliError(f"{name} must be a whole number, got {text!r}") from None
        if value < 0:
            raise CliError(f"{name} must be 0 or more, got {value}")
        return value

    parse.__name__ = name
    return parse


def choice(name: str, options):
    """An argparse ``type=`` that accepts one of ``options`` with a clear message."""

    def parse(text: str) -> str:
        if text not in options:
            raise CliError(f"unknown {name} {text!r} (choose from {', '.join(options)})")
        return text

    parse.__name__ = name
    return parse
