"""The DirectX .x text format's grammar: tokens, numbers, strings and nested objects
(`Kind name { data... children... }`), read into a tree of XObjects that the reader
(engine/assets/directx.py) turns into a model. Objects nest at most MAX_NESTING deep."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from engine.errors import EngineError

_TOKEN = re.compile(r'"[^"]*"|[{};,]|<[^>]*>|[^\s{};,"<]+')
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
MAX_NESTING = 256  # objects inside objects; a real file's frame tree is tens deep (the parser recurses)


@dataclass
class XObject:
    kind: str
    name: str
    line: int
    data: list = field(default_factory=list)
    children: list = field(default_factory=list)

    def find(self, kind: str) -> list[XObject]:
        return [c for c in self.children if c.kind == kind]


class Parser:
    """Tokens of a text .x file read into a tree of XObjects (templates dropped), with
    errors that name the file and line."""

    def __init__(self, text: str, file: str):
        self.file = file
        self.tokens: list[tuple[str, int]] = []
        for lineno, line in enumerate(text.splitlines(), 1):
            cut = re.split(r"//|#", line, maxsplit=1)[0] if ("//" in line or "#" in line) else line
            self.tokens.extend((t, lineno) for t in _TOKEN.findall(cut))
        self.i = 0
        self.depth = 0

    def error(self, message: str, line: int | None = None) -> EngineError:
        if line is None:
            line = self.tokens[min(self.i, len(self.tokens) - 1)][1] if self.tokens else None
        return EngineError(message, self.file, line)

    def peek(self, k: int = 0) -> str | None:
        j = self.i + k
        return self.tokens[j][0] if j < len(self.tokens) else None

    def objects(self) -> list[XObject]:
        out = []
        while self.i < len(self.tokens):
            obj = self.object()
            if obj is not None:
                out.append(obj)
        return out

    def object(self) -> XObject | None:
        kind, line = self.tokens[self.i]
        if kind in ("{", "}", ";", ","):
            raise self.error(f"unexpected '{kind}'")
        self.i += 1
        name = ""
        if self.peek() != "{":
            name = self.peek() or ""
            self.i += 1
        if self.peek() != "{":
            raise self.error(f"expected '{{' after {kind} {name}".rstrip())
        self.i += 1
        obj = XObject(kind, name, line)
        self.depth += 1
        if self.depth > MAX_NESTING:
            raise self.error(f"objects nest more than {MAX_NESTING} levels deep (at {kind} {name})".replace(" )", ")"))
        while True:
            t = self.peek()
            if t is None:
                raise self.error(f"the file ends inside {kind} {name} (opened at line {line}): truncated?")
            if t == "}":
                self.i += 1
                break
            if t in (";", ","):
                self.i += 1
            elif t == "{":  # a reference: { FrameName }
                ref = self.peek(1)
                if ref is None or self.peek(2) != "}":
                    raise self.error("malformed reference (expected { Name })")
                obj.children.append(XObject("ref", ref.strip('"'), self.tokens[self.i][1]))
                self.i += 3
            elif t.startswith('"'):
                obj.data.append(t[1:-1])
                self.i += 1
            elif t.startswith("<"):
                self.i += 1  # a template's uuid
            elif _NUMBER.match(t):
                obj.data.append(float(t))
                self.i += 1
            elif kind == "template":
                self.i += 1
            else:
                obj.children.append(self.object())
        self.depth -= 1
        return None if kind == "template" else obj
