"""Partial screen updates that send only the dirty spans, not whole rows up to them.

Textual 8.2.8's ``ChopsUpdate.render_segments`` (the partial update written to the terminal)
crops a widget's line to ``[widget's left edge, span end)``: a map row whose only change is
at column 80 is resent from column 0, and a row with three dirty spans is resent three times
(measured: a flowing cave's frames doubled in bytes with three spans a row).  ``SpanUpdate``
renders the same update but crops each span exactly, ``[max(x1, chop start), min(x2, chop
end))``, with a cursor move to where it starts.  The cells written are exactly the dirty ones
(a subset of what Textual wrote, with the same content), so the picture is the same.

The line feed Textual writes between rows is left out: every span begins with an absolute
cursor move.  ``InProfundisApp._display`` swaps the update class (Textual is pinned in
``pyproject.toml``; ``tests/tui/test_output_bytes.py`` checks the result cell by cell).
"""

from __future__ import annotations

from rich.console import Console
from rich.control import Control
from textual._compositor import ChopsUpdate


class SpanUpdate(ChopsUpdate):
    """A ``ChopsUpdate`` that writes each dirty span exactly (see module doc)."""

    @classmethod
    def of(cls, update: ChopsUpdate) -> "SpanUpdate":
        return cls(update.chops, update.spans, update.chop_ends)

    def render_segments(self, console: Console) -> str:
        out: list[str] = []
        append = out.append
        move_to = Control.move_to
        for y, x1, x2 in self.spans:
            line = self.chops[y]
            ends = self.chop_ends[y]
            for end, (x, strip) in zip(ends, line.items()):
                if strip is None or x >= x2 or end <= x1:
                    continue
                a, b = max(x, x1), min(end, x2)
                if a >= b:
                    continue
                if a > x or b < end:
                    strip = strip.crop(a - x, b - x)
                append(move_to(a, y).segment.text)
                append(strip.render(console))
        return "".join(out)
