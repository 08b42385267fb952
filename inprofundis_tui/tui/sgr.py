"""Fewer bytes to the terminal: rewrite Rich's SGR codes as minimal state transitions.

Rich renders every segment as ``ESC[<whole style>m text ESC[0m``: a reset after every run and
the whole style again before the next one.  Measured through a pty at 120x40 in 256 colours on
a wet flowing cave, SGR codes were 68% of all bytes (half of them resets).  ``SgrFilter``
tracks the style the terminal really has and the style Rich asks for, and emits a code only
when text is about to be drawn in a style that differs, as the shortest of "change only what
differs" (``ESC[38;5;69m`` when only the foreground changed) and "reset, then everything".

The picture is unchanged: every character is drawn with exactly the attributes Rich asked
for, with one exception that cannot show -- a run of spaces keeps whatever foreground the
terminal has (a space has no ink), so a space between two water cells does not switch colours
twice and rock-to-air is a background change only.  That holds only without reverse,
underline, strike-through or overline, which make a space show its foreground; then the full
style is set as usual.

Safety: before any control sequence whose effect depends on the current style (erasing lines
or the screen fills with the background colour), before any text holding a control character,
and at the end of every write, the terminal is brought to the style Rich asked for.  An SGR
code it does not understand (colon forms, underline colours...) is passed through verbatim and
the state is marked unknown, so the next change is a full reset.  Cursor moves and private
modes (``ESC[?...h``) do not touch the style and pass as they are.
"""

from __future__ import annotations

import re

#: CSI sequences (ESC [ params intermediates final).
_CSI = re.compile(r"(\x1b\[[0-?]*[ -/]*[@-~])")
#: Final bytes of CSI sequences that move the cursor only (no style involved).
_MOVES = frozenset("ABCDEFGHfdr")
#: Attributes: their "on" code -> the code that turns them off.
_OFF = {1: 22, 2: 22, 3: 23, 4: 24, 21: 24, 5: 25, 6: 25, 7: 27, 8: 28, 9: 29,
        51: 54, 52: 54, 53: 55}
_OFF_REMOVES: dict[int, frozenset] = {}
for _on, _off in _OFF.items():
    _OFF_REMOVES[_off] = _OFF_REMOVES.get(_off, frozenset()) | {_on}
#: Attributes under which a space shows its foreground (so a space needs the whole style).
_SPACE_INK = frozenset({4, 7, 9, 21, 53})

#: A terminal style: (attributes (frozenset of on codes), fg code or None, bg code or None).
RESET = (frozenset(), None, None)
UNKNOWN = None


def parse_sgr(params: str, state):
    """The style after ``ESC[<params>m`` applied to ``state``; None if not understood."""
    if state is UNKNOWN:  # only a code that starts with a reset is known after an unknown one
        if params.split(";", 1)[0] not in ("", "0"):
            return None
        state = RESET
    attrs, fg, bg = state
    parts = params.split(";") if params else ["0"]
    i = 0
    n = len(parts)
    try:
        while i < n:
            p = parts[i]
            c = int(p) if p else 0
            if c == 0:
                attrs, fg, bg = RESET
            elif c in _OFF:
                attrs = attrs | {c}
            elif c in _OFF_REMOVES:
                attrs = attrs - _OFF_REMOVES[c]
            elif 30 <= c <= 37 or 90 <= c <= 97:
                fg = p
            elif c == 39:
                fg = None
            elif 40 <= c <= 47 or 100 <= c <= 107:
                bg = p
            elif c == 49:
                bg = None
            elif c in (38, 48):
                mode = parts[i + 1]
                k = 3 if mode == "5" else 5 if mode == "2" else 0
                if not k or i + k > n:
                    return None
                code = ";".join(parts[i : i + k])
                for q in parts[i + 1 : i + k]:
                    int(q)
                if c == 38:
                    fg = code
                else:
                    bg = code
                i += k
                continue
            else:
                return None
            i += 1
    except (ValueError, IndexError):
        return None
    return (frozenset(attrs), fg, bg)


def _codes(state) -> list[str]:
    attrs, fg, bg = state
    out = [str(a) for a in sorted(attrs)]
    if fg is not None:
        out.append(fg)
    if bg is not None:
        out.append(bg)
    return out


def transition(cur, want) -> str:
    """The shortest SGR sequence taking the terminal from style ``cur`` to ``want``."""
    if cur == want:
        return ""
    full_codes = _codes(want)
    if cur == RESET:
        return f"\x1b[{';'.join(full_codes)}m"
    full = f"\x1b[{';'.join(['0', *full_codes])}m" if full_codes else "\x1b[0m"
    if cur is UNKNOWN:
        return full
    ca, cf, cb = cur
    wa, wf, wb = want
    offs = sorted({_OFF[a] for a in ca - wa})
    removed = set()
    for o in offs:
        removed |= _OFF_REMOVES[o]
    adds = sorted((wa - ca) | (wa & removed))
    codes = [str(o) for o in offs] + [str(a) for a in adds]
    if wf != cf:
        codes.append(wf if wf is not None else "39")
    if wb != cb:
        codes.append(wb if wb is not None else "49")
    inc = f"\x1b[{';'.join(codes)}m"
    return inc if len(inc) < len(full) else full


class SgrFilter:
    """Stateful rewriter of one terminal's output stream (see module doc)."""

    def __init__(self) -> None:
        self.cur = RESET  # what the terminal has (after the app's first reset)
        self.want = RESET  # what the stream asked for
        self._trans: dict = {}
        self._parse: dict = {}
        self._carry = ""  # the start of an escape sequence split across two writes
        self.bytes_in = 0
        self.bytes_out = 0

    def _go(self, out: list, want) -> None:
        cur = self.cur
        if cur != want:
            key = (cur, want)
            t = self._trans.get(key)
            if t is None:
                t = self._trans[key] = transition(cur, want)
            out.append(t)
            self.cur = want

    def _space_ink_free(self) -> bool:
        """May spaces be drawn with any foreground? (no attribute that inks a space)"""
        cur, want = self.cur, self.want
        if cur is UNKNOWN or want is UNKNOWN:
            return False
        return not (want[0] & _SPACE_INK)

    def feed(self, data: str) -> str:
        if self._carry:
            data, self._carry = self._carry + data, ""
        i = data.rfind("\x1b", max(0, len(data) - 64))
        if i >= 0:
            tail = data[i:]
            if (len(tail) == 1 or tail[1] == "[") and not _CSI.match(tail):
                data, self._carry = data[:i], tail  # a sequence cut by the write: keep it whole
        out: list[str] = []
        parse = self._parse
        for k, part in enumerate(_CSI.split(data)):
            if not part:
                continue
            if k & 1 == 0:  # text
                want = self.want
                if want != self.cur:
                    if part.strip(" ") == "" and self._space_ink_free():
                        # spaces: only the background (and attributes) matter; keep the fg
                        self._go(out, (want[0], self.cur[1], want[2]))
                    else:
                        self._go(out, want)
                out.append(part)
                continue
            final = part[-1]
            if final == "m":
                params = part[2:-1]
                key = (params, self.want)
                nxt = parse.get(key, False)
                if nxt is False:
                    nxt = parse[key] = parse_sgr(params, self.want)
                if nxt is None:  # not understood: pass it on verbatim, state unknown
                    self._go(out, self.want)
                    out.append(part)
                    self.cur = self.want = UNKNOWN
                else:
                    self.want = nxt
                continue
            if final in _MOVES or part.startswith("\x1b[?"):
                out.append(part)
                continue
            self._go(out, self.want)  # erase etc. use the current background
            out.append(part)
        self._go(out, self.want)
        text = "".join(out)
        self.bytes_in += len(data)
        self.bytes_out += len(text)
        return text


def filtered_driver(base: type) -> type:
    """A subclass of the Textual driver class ``base`` whose output goes through SgrFilter."""

    class SgrDriver(base):  # type: ignore[misc, valid-type]
        def write(self, data: str) -> None:
            f = self.__dict__.get("_sgr_filter")
            if f is None:
                f = self._sgr_filter = SgrFilter()
            super().write(f.feed(data))

    SgrDriver.__name__ = SgrDriver.__qualname__ = f"Sgr{base.__name__}"
    return SgrDriver
