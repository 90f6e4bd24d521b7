"""BVH motion-capture reader (Biovision hierarchy, the plain-text format of the CMU
database) into a `Model`: a skeleton, one clip, no mesh (drawn as bones).

The rules, as read here:
- `HIERARCHY`: `ROOT` / `JOINT NAME { OFFSET x y z  CHANNELS n names...  children }`, and
  `End Site { OFFSET x y z }`, which becomes a leaf joint named `<parent>_end`.
- A joint's local transform is translate(OFFSET + its position channels) x R, where R
  composes the rotation channels in the file's order (`Zrotation Yrotation Xrotation` is
  R = Rz Ry Rx for column vectors), in degrees. Any of the six channels, each at most
  once, in any order, on any joint.
- `MOTION`: `Frames: F`, `Frame Time: dt`, then F lines of numbers, one per channel in
  hierarchy order. Frame k is keyed at k dt (rotations slerped between frames).
- Whitespace is spaces or tabs, lines end in LF or CRLF. Lines past the F frames are
  ignored with a warning. Units are the file's, times `scale` (CMU files use about
  0.056444 m per unit).

A broken file is one EngineError with its line: unbalanced braces, an unknown channel
name, truncated motion, a frame line whose numbers do not match the channel count, a
value that is not a finite number, a frame time of 0 or less.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from engine.assets.model import Channel, Clip, Model, Skeleton, Skin
from engine.core.system import log
from engine.errors import EngineError
from engine.math import quat

CHANNEL_NAMES = ("xposition", "yposition", "zposition", "xrotation", "yrotation", "zrotation")
_TOKEN = re.compile(r"[{}]|[^\s{}]+")


@dataclass
class BvhJoint:
    """One joint as written: name, parent index, offset and channel names (lower case)."""

    name: str
    parent: int
    line: int
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    channels: list[str] = field(default_factory=list)
    end_site: bool = False
    depth: int = 0      # joints above it


@dataclass
class BvhData:
    """The file's contents before conversion: joints, frame time and the (F, C) motion."""

    joints: list[BvhJoint]
    frame_time: float
    motion: np.ndarray


MAX_DEPTH = 256  # joints inside joints; real skeletons are tens deep (the parser recurses)


class _Hierarchy:
    """Token reader over the HIERARCHY section, with the line of every token."""

    def __init__(self, lines: list[str], file: str):
        self.file = file
        self.tokens = [(t, n) for n, line in enumerate(lines, 1) for t in _TOKEN.findall(line)]
        self.i = 0
        self.joints: list[BvhJoint] = []

    def error(self, message: str, line: int | None = None) -> EngineError:
        if line is None:
            line = self.tokens[min(self.i, len(self.tokens) - 1)][1] if self.tokens else 1
        return EngineError(message, self.file, line)

    def next(self, what: str) -> tuple[str, int]:
        if self.i >= len(self.tokens):
            raise self.error(f"the file ends where {what} was expected (truncated?)")
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def parse(self) -> int:
        """Read from HIERARCHY to MOTION; the index of the MOTION token."""
        tok, line = self.next("HIERARCHY")
        if tok.upper() != "HIERARCHY":
            raise self.error(f"expected HIERARCHY, got {tok!r}: not a BVH file?", line)
        while True:
            tok, line = self.next("ROOT or MOTION")
            if tok.upper() == "ROOT":
                self.joint(-1, line)
            elif tok.upper() == "MOTION":
                if not self.joints:
                    raise self.error("no ROOT before MOTION", line)
                return self.i
            elif tok == "}":
                raise self.error("unbalanced braces: '}' with no joint open", line)
            else:
                raise self.error(f"expected ROOT or MOTION, got {tok!r}", line)

    def joint(self, parent: int, line: int, end_site: bool = False) -> None:
        if end_site:
            site, sline = self.next("Site")
            if site.lower() != "site":
                raise self.error(f"expected 'End Site', got 'End {site}'", sline)
            name = f"{self.joints[parent].name}_end"
        else:
            name, _ = self.next("a joint name")
        index = len(self.joints)
        depth = 0 if parent < 0 else self.joints[parent].depth + 1
        if depth >= MAX_DEPTH:
            raise self.error(f"joints nest more than {MAX_DEPTH} levels deep (at {name})", line)
        j = BvhJoint(name, parent, line, end_site=end_site, depth=depth)
        self.joints.append(j)
        tok, tline = self.next("'{'")
        if tok != "{":
            raise self.error(f"expected '{{' after {name}, got {tok!r}", tline)
        while True:
            if self.i >= len(self.tokens):
                raise self.error(f"unbalanced braces: the file ends inside {name} (opened at line {line})")
            tok, tline = self.next("'}'")
            key = tok.upper()
            if tok == "}":
                return
            if key == "OFFSET":
                j.offset = np.array([self.number(tline) for _ in range(3)])
            elif key == "CHANNELS" and not end_site:
                self.channels(j, tline)
            elif key == "JOINT" and not end_site:
                self.joint(index, tline)
            elif key == "END" and not end_site:
                self.joint(index, tline, end_site=True)
            elif key == "MOTION":
                raise self.error(f"unbalanced braces: MOTION inside {name} (opened at line {line})", tline)
            else:
                raise self.error(f"unexpected {tok!r} in {name}", tline)

    def number(self, line: int) -> float:
        tok, tline = self.next("a number")
        try:
            v = float(tok)
        except ValueError:
            raise self.error(f"expected a number, got {tok!r}", tline) from None
        if not np.isfinite(v):
            raise self.error(f"expected a finite number, got {tok!r}", tline)
        return v

    def channels(self, j: BvhJoint, line: int) -> None:
        tok, tline = self.next("a channel count")
        if not tok.isdigit():
            raise self.error(f"CHANNELS: expected a count, got {tok!r}", tline)
        names = []
        for _ in range(int(tok)):
            name, nline = self.next("a channel name")
            if name.lower() not in CHANNEL_NAMES:
                raise self.error(f"unknown channel {name!r} in {j.name} (known: Xposition, Yposition, "
                                 "Zposition, Xrotation, Yrotation, Zrotation)", nline)
            if name.lower() in names:
                raise self.error(f"channel {name!r} repeated in {j.name}", nline)
            names.append(name.lower())
        j.channels = names


def read_bvh(path: str | Path) -> BvhData:
    """Parse a BVH file (no conversion); EngineError with the line for a broken file."""
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise EngineError("model not found", file) from None
    except OSError as exc:
        raise EngineError(f"cannot read model: {exc.strerror}", file) from None
    lines = text.splitlines()
    motion_at = next((n for n, line in enumerate(lines) if line.strip().upper().startswith("MOTION")), None)
    head = lines if motion_at is None else lines[: motion_at + 1]
    h = _Hierarchy(head, file)
    h.parse()
    frames, frame_time, first = _motion_header(lines, motion_at + 1, file)
    channels = sum(len(j.channels) for j in h.joints)
    return BvhData(h.joints, frame_time, _motion(lines, first, frames, channels, file))


def _motion_header(lines: list[str], start: int, file: str) -> tuple[int, float, int]:
    """`Frames: F` and `Frame Time: dt` after MOTION: (F, dt, index of the first frame line)."""
    i = start
    values = []
    for label, pattern in (("Frames:", r"frames\s*:\s*(\S+)"), ("Frame Time:", r"frame\s+time\s*:\s*(\S+)")):
        while i < len(lines) and not lines[i].strip():
            i += 1
        if i >= len(lines):
            raise EngineError(f"truncated motion: the file ends before '{label}'", file, i)
        m = re.fullmatch(pattern, lines[i].strip(), re.IGNORECASE)
        if m is None:
            raise EngineError(f"expected '{label} ...', got {lines[i].strip()[:40]!r}", file, i + 1)
        try:
            v = float(m.group(1))
        except ValueError:
            raise EngineError(f"{label} expected a number, got {m.group(1)!r}", file, i + 1) from None
        values.append((v, i + 1))
        i += 1
    (frames, fline), (dt, tline) = values
    if not np.isfinite(frames) or frames != int(frames) or frames < 0:  # Frames: nan / inf, before int()
        raise EngineError(f"Frames: expected a whole number, got {frames:g}", file, fline)
    if not np.isfinite(dt) or dt <= 0:
        raise EngineError(f"Frame Time must be above 0 seconds, got {dt:g}", file, tline)
    return int(frames), dt, i


def _motion(lines: list[str], first: int, frames: int, channels: int, file: str) -> np.ndarray:
    """The (frames, channels) numbers of the frame lines, checked line by line."""
    rows: list[str] = []
    numbers: list[int] = []
    counts: list[int] = []
    i = first
    while len(rows) < frames and i < len(lines):
        n = len(lines[i].split())
        i += 1
        if n:
            rows.append(lines[i - 1])
            numbers.append(i)
            counts.append(n)
    if len(rows) < frames:
        raise EngineError(f"truncated motion: Frames says {frames}, the file has {len(rows)} frame lines",
                          file, len(lines))
    if any(line.strip() for line in lines[i:]):
        log.warning("%s:%d: lines after the %d frames are ignored", file, i + 1, frames)
    bad = np.flatnonzero(np.array(counts, dtype=np.int64) != channels)
    if len(bad):
        k = int(bad[0])
        raise EngineError(f"frame {k} has {counts[k]} numbers, the channels need {channels}", file, numbers[k])
    try:  # C-speed parse of the whole block; text that is not a number stops it short
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            flat = np.fromstring(" ".join(rows), dtype=np.float64, sep=" ")
    except ValueError:
        flat = np.zeros(0)
    if flat.size != frames * channels:
        for k, r in enumerate(rows):
            for x in r.split():
                try:
                    float(x)
                except ValueError:
                    raise EngineError(f"frame {k}: expected a number, got {x!r}", file, numbers[k]) from None
        raise EngineError("the motion's numbers could not be read", file, numbers[0])
    data = flat.reshape(frames, channels)
    finite = np.isfinite(data)
    if not finite.all():
        k, c = (int(v[0]) for v in np.nonzero(~finite))
        raise EngineError(f"frame {k}: channel {c} is {data[k, c]} (not a finite number)", file, numbers[k])
    return data


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a*b of component-major quaternions (4, ...), written out: for
    every joint of every frame at once this is several times faster than the gathers."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz])


def load_bvh(path: str | Path, scale: float = 1.0) -> Model:
    """A BVH file as a Model: every joint (End Sites too) in one skin, one clip named after
    the file's stem (none when Frames is 0), lengths times `scale`."""
    data = read_bvh(path)
    return to_model(data, str(path), Path(path).stem, scale)


def to_model(data: BvhData, file: str, clip_name: str, scale: float = 1.0) -> Model:
    joints = data.joints
    n = len(joints)
    names = [j.name for j in joints]
    keys = [name if names.count(name) == 1 else f"node_{i}" for i, name in enumerate(names)]
    offsets = np.array([j.offset for j in joints]) * scale
    sk = Skeleton(names, keys, np.array([j.parent for j in joints], dtype=np.int64), offsets,
                  np.tile(quat.IDENTITY, (n, 1)), np.ones((n, 3)), np.arange(n))
    from engine.animation.local_to_world import world_matrices

    rest_world = world_matrices(sk, sk.rest_t, sk.rest_r, sk.rest_s)
    skin = Skin("bvh", np.arange(n), np.linalg.inv(rest_world))
    clips = [] if len(data.motion) == 0 else [_clip(data, offsets, scale, clip_name)]
    return Model(file, sk, [skin], [], clips)


def _clip(data: BvhData, offsets: np.ndarray, scale: float, name: str) -> Clip:
    """Rotation keys for every joint with rotation channels, translation keys (offset plus
    the position channels) for every joint with position channels."""
    motion = data.motion
    frames = len(motion)
    times = np.arange(frames) * data.frame_time
    channels: list[Channel] = []
    column = 0
    rot_joints, rot_axes, rot_cols = [], [], []
    for index, j in enumerate(data.joints):
        rot = [(c, column + k) for k, c in enumerate(j.channels) if c.endswith("rotation")]
        pos = [(c, column + k) for k, c in enumerate(j.channels) if c.endswith("position")]
        column += len(j.channels)
        if rot:
            rot_joints.append(index)
            rot_axes.append([CHANNEL_NAMES.index(c) - 3 for c, _ in rot] + [0] * (3 - len(rot)))
            rot_cols.append([k for _, k in rot] + [-1] * (3 - len(rot)))
        if pos:
            t = np.repeat(offsets[index][None], frames, axis=0)
            for c, k in pos:
                t[:, CHANNEL_NAMES.index(c)] += motion[:, k] * scale
            channels.append(Channel(index, "translation", "LINEAR", times, t))
    if rot_joints:
        cols = np.array(rot_cols)
        padded = np.concatenate([motion, np.zeros((frames, 1))], axis=1)  # column -1: angle 0
        half = np.radians(padded[:, cols].transpose(2, 0, 1)) * 0.5       # (3, F, J)
        axes = np.array(rot_axes)
        jj = np.arange(len(axes))
        q = []
        for k in range(3):  # a turn about one axis, component-major: (sin(a/2) on that axis, cos(a/2))
            qk = np.zeros((4,) + half.shape[1:])
            qk[3] = np.cos(half[k])
            qk[axes[:, k], :, jj] = np.sin(half[k]).T
            q.append(qk)
        # the file's order: first channel outermost
        rotations = _product(_product(q[0], q[1]), q[2]).transpose(2, 1, 0)  # (J, F, 4)
        channels += [Channel(j, "rotation", "LINEAR", times, rotations[i]) for i, j in enumerate(rot_joints)]
    channels.sort(key=lambda c: (c.node, c.path))
    return Clip(name, channels, {"frame_time": data.frame_time, "frames": frames})
