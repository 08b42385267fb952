"""User-facing errors of the command line: printed as one line, exit status 2."""

from __future__ import annotations


class CliError(Exception):
    """A bad argument or input; ``str()`` is the message after ``error: ``."""


class UsageError(CliError):
    """An argument the parser rejected."""


def int_at_least(name: str, low: int):
    """An argparse ``type=`` for a whole number >= ``low`` with a clear message."""

    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise CliError(f"{name} must be a whole number, got {text!r}") from None
        if value < low:
            what = "0 or more" if low == 0 else f"at least {low}"
            raise CliError(f"{name} must be {what}, got {value}")
        return value

    parse.__name__ = name
    return parse


def nonneg_int(name: str):
    """A whole number >= 0 (``int_at_least(name, 0)``)."""
    return int_at_least(name, 0)


def positive_int(name: str):
    """A whole number >= 1 (counts that cannot be zero: threads, frame rates, board sizes)."""
    return int_at_least(name, 1)


def int_between(name: str, lo: int, hi: int):
    """An argparse ``type=`` for a whole number in ``lo .. hi`` (one message for both ends)."""

    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise CliError(f"{name} must be a whole number, got {text!r}") from None
        if not lo <= value <= hi:
            raise CliError(f"{name} must be between {lo} and {hi}, got {value}")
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
