"""A tiny terminal emulator for output tests: cursor moves, SGR, text, CR/LF, erase.

Each cell holds (character, style) with the style as ``tui.sgr.parse_sgr`` keeps it
(attributes, fg, bg).  ``cells()`` normalises what cannot be seen: a space without an attribute
that inks it (underline, reverse, strike, overline) shows no foreground, so its fg is dropped.
Anything it does not understand raises, so a test never passes on output it could not read.
"""

from __future__ import annotations

import re

from inprofundis_tui.tui.sgr import _SPACE_INK, RESET, parse_sgr

_TOKEN = re.compile(r"\x1b\[([0-?]*)([ -/]*)([@-~])|\x1b(.)|([\r\n])|([^\x1b\r\n]+)")


class Term:
    def __init__(self, width: int, height: int) -> None:
        self.w, self.h = width, height
        self.grid = [[(" ", RESET)] * width for _ in range(height)]
        self.x = self.y = 0
        self.style = RESET

    def feed(self, data: str) -> "Term":
        pos = 0
        for m in _TOKEN.finditer(data):
            assert m.start() == pos, f"unreadable output at {pos}: {data[pos:pos + 20]!r}"
            pos = m.end()
            params, _inter, final, esc, ctl, text = m.groups()
            if final is not None:
                self._csi(params, final)
            elif esc is not None:
                pass  # two-byte escapes (keypad modes...): no cell or style effect
            elif ctl == "\r":
                self.x = 0
            elif ctl == "\n":
                self.y = min(self.h - 1, self.y + 1)
            else:
                row = self.grid[self.y]
                for ch in text:
                    if self.x < self.w:
                        row[self.x] = (ch, self.style)
                    self.x += 1
        assert pos == len(data)
        return self

    def _csi(self, params: str, final: str) -> None:
        if final == "m":
            st = parse_sgr(params, self.style)
            assert st is not None, f"SGR not understood: {params!r}"
            self.style = st
        elif final in "Hf":
            parts = (params.split(";") + ["", ""])[:2]
            self.y = min(self.h, max(1, int(parts[0] or 1))) - 1
            self.x = min(self.w, max(1, int(parts[1] or 1))) - 1
        elif final == "J" and params in ("2", "3"):
            self.grid = [[(" ", self.style)] * self.w for _ in range(self.h)]
        elif params.startswith("?") or final in "lhtq":
            pass  # private modes, sync markers, window ops: no cell effect
        else:
            raise AssertionError(f"CSI not handled: {params!r}{final}")

    def cells(self) -> list[list[tuple]]:
        out = []
        for row in self.grid:
            line = []
            for ch, (attrs, fg, bg) in row:
                if ch == " " and not attrs & _SPACE_INK:
                    fg = None
                line.append((ch, (attrs, fg, bg)))
            out.append(line)
        return out
