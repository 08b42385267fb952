"""The message log: repeated messages collapse ("x3"), everything is kept for scrolling.

Textual-free; the game screen shows the tail, the morgue file the last lines.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Entries kept (older ones are dropped; a long game stays small in saves).
KEEP = 500


@dataclass
class Message:
    text: str
    turn: int
    count: int = 1
    danger: bool = False  # a hazard message (interrupts resting)

    def shown(self) -> str:
        return self.text if self.count == 1 else f"{self.text} x{self.count}"


class MessageLog:
    def __init__(self) -> None:
        self.entries: list[Message] = []

    def add(self, text: str, turn: int, danger: bool = False) -> Message:
        """Append ``text``; the same text as the last entry only bumps its count."""
        if self.entries and self.entries[-1].text == text:
            last = self.entries[-1]
            last.count += 1
            last.turn = turn
            last.danger = last.danger or danger
            return last
        m = Message(text, turn, 1, danger)
        self.entries.append(m)
        if len(self.entries) > KEEP:
            del self.entries[: len(self.entries) - KEEP]
        return m

    def last(self, n: int) -> list[str]:
        return [m.shown() for m in self.entries[-n:]]

    def to_json(self) -> list:
        return [[m.text, m.turn, m.count, m.danger] for m in self.entries]

    @classmethod
    def from_json(cls, data) -> "MessageLog":
        log = cls()
        for text, turn, count, danger in data:
            log.entries.append(Message(str(text), int(turn), int(count), bool(danger)))
        return log
