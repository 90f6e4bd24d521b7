"""Hypothesis strategies that mutate real files for the fuzz tests (tests/test_fuzz_loaders.py):
byte flips, truncations, dropped, doubled and swapped lines, inserted tokens, numbers made
huge, negative, NaN or text; for glTF also edits of the JSON tree (a value replaced, a key
dropped, a list item doubled) and of the binary buffer (NaN floats, indices out of range)."""

from __future__ import annotations

import json
import re
import struct

from hypothesis import strategies as st

NUMBER = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
# what a number becomes: huge, tiny, NaN and infinity as YAML, JSON and C write them, text
NUMBERS = (b"1e308", b"-1e308", b"1e999", b"1e-320", b"99999999999", b"4294967297", b"-2147483649",
           b"-1", b"0", b"-0.0", b"nan", b"NaN", b".nan", b"inf", b"-inf", b".inf", b"Infinity",
           b"abc", b'""', b"[]", b"{}", b"null", b"~", b"true", b"0x10", b"1_000")
# what may be pushed into the text: structure, quotes, YAML aliases and tags, control bytes
TOKENS = (b"{", b"}", b"[", b"]", b":", b",", b";", b'"', b"'", b"-", b"\n", b"\t", b"  ", b"&a ",
          b"*a", b"!!python/object:os.system ", b"!!binary ", b"!!timestamp ", b"!!int ",
          b"!!float ", b"!!set ", b"!!omap ", b"<<: ", b"#", b"\x00", b"\xff", b"\r", b"%")


def glb_parts(data: bytes) -> tuple[dict, bytes]:
    """The JSON document and the BIN chunk of a .glb file."""
    n = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20:20 + n]), data[28 + n:]


def make_glb(doc: dict, blob: bytes) -> bytes:
    """A .glb file of a JSON document and a BIN chunk, lengths and padding right."""
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    return (struct.pack("<4sII", b"glTF", 2, 28 + len(text) + len(blob)) + struct.pack("<II", len(text), 0x4E4F534A)
            + text + struct.pack("<II", len(blob), 0x004E4942) + blob)


# ---- mutations of any file, as bytes ----

def _flip(draw, data: bytes) -> bytes:
    if not data:
        return data
    i = draw(st.integers(0, len(data) - 1))
    return data[:i] + bytes([data[i] ^ draw(st.integers(1, 255))]) + data[i + 1:]


def _truncate(draw, data: bytes) -> bytes:
    return data[:draw(st.integers(0, max(0, len(data) - 1)))]


def _insert(draw, data: bytes) -> bytes:
    i = draw(st.integers(0, len(data)))
    return data[:i] + draw(st.sampled_from(TOKENS)) + data[i:]


def _lines(draw, data: bytes, action: str) -> bytes:
    lines = data.split(b"\n")
    i = draw(st.integers(0, len(lines) - 1))
    if action == "drop":
        del lines[i]
    elif action == "double":
        lines.insert(i, lines[i])
    else:  # swap with another line
        j = draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
    return b"\n".join(lines)


def _number(draw, data: bytes) -> bytes:
    found = list(NUMBER.finditer(data))
    if not found:
        return data
    m = found[draw(st.integers(0, len(found) - 1))]
    new = draw(st.one_of(st.sampled_from(NUMBERS), st.just(b"negate"), st.just(b"scale")))
    if new == b"negate":
        new = m.group()[1:] if m.group().startswith(b"-") else b"-" + m.group()
    elif new == b"scale":  # the same number a million times larger (a count, an index, a length)
        new = m.group() + b"000000" if m.group().isdigit() else m.group() + b"e6"
    return data[:m.start()] + new + data[m.end():]


TEXT_MUTATIONS = {
    "flip": _flip, "truncate": _truncate, "insert": _insert, "number": _number,
    "drop line": lambda draw, d: _lines(draw, d, "drop"),
    "double line": lambda draw, d: _lines(draw, d, "double"),
    "swap lines": lambda draw, d: _lines(draw, d, "swap"),
}


@st.composite
def mutated_text(draw, seed: bytes, kinds: tuple[str, ...] = tuple(TEXT_MUTATIONS)) -> bytes:
    """`seed` after one to three of the text mutations."""
    data = seed
    for _ in range(draw(st.integers(1, 3))):
        data = TEXT_MUTATIONS[draw(st.sampled_from(kinds))](draw, data)
    return data


# ---- glTF: the JSON tree and the binary buffer ----

LEAVES = st.one_of(st.none(), st.booleans(), st.sampled_from([-1, 0, 1, 2, 3, 5123, 5126, 2**31, 2**53, -2**31]),
                   st.integers(-3, 10**7), st.floats(allow_nan=True, allow_infinity=True),
                   st.sampled_from(["", "x", "VEC3", "SCALAR", "MAT4", "data:,", "../x.bin", "/etc/passwd"]),
                   st.lists(st.integers(-2, 40), max_size=4), st.just({}), st.just([]))


def _paths(node, prefix=()):
    """Every (key or index) path into a JSON tree, parents before children."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        yield prefix + (k,)
        yield from _paths(v, prefix + (k,))


@st.composite
def mutated_json(draw, doc: dict) -> dict:
    """A copy of a glTF document with one to three edits: a value replaced by an odd one, a
    key dropped, or a list item doubled."""
    doc = json.loads(json.dumps(doc))
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        if not paths:
            break
        path = paths[draw(st.integers(0, len(paths) - 1))]
        parent = doc
        for p in path[:-1]:
            parent = parent[p]
        action = draw(st.sampled_from(["replace", "replace", "replace", "drop", "double"]))
        if action == "replace":
            parent[path[-1]] = draw(LEAVES)
        elif action == "drop":
            del parent[path[-1]]
        elif isinstance(parent, list):
            parent.insert(path[-1], json.loads(json.dumps(parent[path[-1]])))
    return doc


BIN_VALUES = [("<f", float("nan")), ("<f", float("inf")), ("<f", -1e38), ("<f", 1e38), ("<f", 0.0),
              ("<f", -1.0), ("<H", 0xFFFF), ("<B", 0xFF), ("<I", 0xFFFFFFFF), ("<H", 300)]


@st.composite
def mutated_blob(draw, blob: bytes) -> bytes:
    """The binary buffer with one to four values overwritten at aligned places: NaN,
    infinite or huge floats, indices far out of range."""
    b = bytearray(blob)
    for _ in range(draw(st.integers(1, 4))):
        fmt, value = draw(st.sampled_from(BIN_VALUES))
        size = struct.calcsize(fmt)
        if len(b) < size:
            break
        at = draw(st.integers(0, (len(b) - size) // size)) * size
        struct.pack_into(fmt, b, at, value)
    return bytes(b)


@st.composite
def mutated_glb(draw, seed: bytes) -> bytes:
    """A .glb: its JSON edited, its buffer overwritten, both, or the file's bytes mutated."""
    how = draw(st.sampled_from(["json", "blob", "both", "bytes"]))
    if how == "bytes":
        return draw(mutated_text(seed, ("flip", "truncate", "insert")))
    doc, blob = glb_parts(seed)
    if how in ("json", "both"):
        doc = draw(mutated_json(doc))
    if how in ("blob", "both"):
        blob = draw(mutated_blob(blob))
    return make_glb(doc, blob)


@st.composite
def mutated_gltf(draw, seed: bytes) -> bytes:
    """A .gltf: its JSON tree edited, or its text mutated."""
    if draw(st.booleans()):
        return json.dumps(draw(mutated_json(json.loads(seed)))).encode()
    return draw(mutated_text(seed))
