"""hw2: the spline, the arc-length table against Gauss-Legendre quadrature, the ease
curves, and the walk along the shipped path (on the curve, at rest at both ends, steady
cruise, planted feet, smooth heading), plus its bad inputs."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error, engine

from engine.geom.arc_length import build
from engine.geom.bezier import spline_through
from engine.geom.ease import Ease
from engine.run.app import App

POINTS = np.loadtxt(ROOT / "assets" / "character_path_points.txt")


def gauss_legendre_length(spline, u0: float, u1: float, tol: float = 1e-12) -> float:
    """Adaptive Gauss-Legendre integral of |B'(u)| from u0 to u1 (independent of the table)."""
    x, w = np.polynomial.legendre.leggauss(10)

    def gl(a, b):
        u = 0.5 * (b - a) * x + 0.5 * (b + a)
        return 0.5 * (b - a) * np.sum(w * np.linalg.norm(spline.derivative(u), axis=1))

    def adapt(a, b, whole, depth):
        m = 0.5 * (a + b)
        left, right = gl(a, m), gl(m, b)
        if depth > 30 or abs(left + right - whole) < tol:
            return left + right
        return adapt(a, m, left, depth + 1) + adapt(m, b, right, depth + 1)

    total = 0.0
    edges = np.unique(np.concatenate([[u0, u1], np.arange(np.ceil(u0), np.floor(u1) + 1)]))
    edges = edges[(edges >= u0) & (edges <= u1)]
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        total += adapt(a, b, gl(a, b), 0)
    return total


@pytest.mark.parametrize("seed", [None, 1, 2, 3, 4])
def test_arc_length_matches_gauss_legendre(seed):
    if seed is None:
        pts = POINTS
    else:
        rng = np.random.default_rng(seed)
        pts = np.cumsum(rng.normal(scale=2.0, size=(12, 3)) * [1, 0, 1], axis=0)
    spline = spline_through(pts, 0.15)
    table = build(spline)
    total = gauss_legendre_length(spline, 0.0, float(spline.segments))
    assert abs(table.total - total) / total < 1e-4
    rng = np.random.default_rng(0)
    for u in rng.uniform(0, spline.segments, 25):
        exact = gauss_legendre_length(spline, 0.0, u)
        assert abs(table.length_at(u) - exact) / total < 1e-4
    u = rng.uniform(0, spline.segments, 1000)  # and the inverse, vectorised
    assert np.abs(table.param_at(table.length_at(u)) - u).max() < 1e-6


def test_spline_passes_points_with_c1_tangents():
    spline = spline_through(POINTS, 0.15)
    assert np.allclose(spline.point(np.arange(len(POINTS))), POINTS)
    k = np.arange(1, len(POINTS) - 1)
    left = spline.derivative(k - 1e-12)
    right = spline.derivative(k + 0.0)
    assert np.allclose(left, right, atol=1e-6)
    # the documented handle: 3 * 0.15 * (P[i+1] - P[i-1])
    assert np.allclose(right, 3 * 0.15 * (POINTS[k + 1] - POINTS[k - 1]))
    closed = spline_through(POINTS, 0.15, closed=True)
    assert closed.segments == len(POINTS) and np.allclose(closed.point(len(POINTS) - 1e-12), POINTS[0])


def test_straight_pieces_are_concatenated():
    spline = spline_through(np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]), 0.15)
    table = build(spline, samples_per_segment=64)
    assert len(table.params) == 2 and table.total == pytest.approx(3.0)
    assert table.length_at(1.5) == pytest.approx(1.5, abs=0.05)  # the parameter is not arc length


@pytest.mark.parametrize("kind", ["parabolic", "sine"])
def test_ease_curves(kind):
    e = Ease(30.0, 1.2, 1.5, 2.0, kind)
    t = np.linspace(0, e.duration, 20001)
    d, v = e.distance(t), e.velocity(t)
    assert d[0] == 0 and d[-1] == pytest.approx(30.0) and v[0] == 0 and v[-1] == pytest.approx(0, abs=1e-12)
    assert np.all(np.diff(d) >= -1e-12) and np.abs(np.diff(v)).max() < 2e-3  # continuous velocity (steps of 1.3 ms)
    assert np.allclose(np.gradient(d, t)[10:-10], v[10:-10], atol=2e-3)
    assert np.allclose(v[(t > 1.6) & (t < e.duration - 2.1)], 1.2)
    with pytest.raises(ValueError, match="overlap"):
        Ease(2.0, 1.2, 1.5, 2.0, kind)
    with pytest.raises(ValueError, match="above 0"):
        Ease(2.0, 0.0, 1.5, 2.0, kind)


@pytest.fixture(scope="module")
def walk():
    """The hw2 scene run to its end: per-frame root, heading, speed and feet."""
    return _record()


def _record(overrides=()):
    app = App.load(str(ROOT / "games" / "hw2.yaml"), list(overrides))
    from engine.animation.character import Character
    from engine.components import Transform

    guy = app.world.by_name("guy")
    ch, tr = app.world.get(guy, Character), app.world.get(guy, Transform)
    sk = ch.asset.skeleton
    feet = {side: [sk.index(n) for n in names] for side, names in
            (("left", ("Bone16", "Bone17")), ("right", ("Bone20", "Bone21")))}
    frames = round(app.plugins.call("suggested_seconds", app=app) / app.dt)
    rec = {"pos": [], "heading": [], "speed": [], "left": [], "right": [], "run_share": []}
    for _ in range(frames):
        app.step()
        m = app.plugins.call("dump_metrics", app=app)[0]
        rec["pos"].append(tr.position.copy())
        rec["heading"].append(m["heading"])
        rec["speed"].append(m["speed"])
        rec["run_share"].append(m.get("run_share", 0.0))
        world = tr.matrix() @ ch.world
        for side, idx in feet.items():
            rec[side].append(world[idx, :3, 3])
    out = {k: np.array(v) for k, v in rec.items()}
    out["dt"] = app.dt
    out["spline"] = spline_through(POINTS, 0.15)
    return out


def test_walk_follows_the_curve(walk):
    dense = walk["spline"].point(np.linspace(0, walk["spline"].segments, 100001))[:, [0, 2]]
    pos = walk["pos"][:, [0, 2]]
    d = np.array([np.min(np.linalg.norm(dense - p, axis=1)) for p in pos[::5]])
    assert d.max() < 0.01
    for p in POINTS[:, [0, 2]]:  # passes every point (frames are 2 cm apart at cruise)
        assert np.min(np.linalg.norm(pos - p, axis=1)) < 0.011
    assert walk["speed"][0] < 0.02 and walk["speed"][-1] == 0.0
    assert np.linalg.norm(pos[-1] - POINTS[-1, [0, 2]]) < 1e-6


def test_cruise_speed_is_steady(walk):
    pos, dt = walk["pos"][:, [0, 2]], walk["dt"]
    measured = np.linalg.norm(np.diff(pos, axis=0), axis=1) / dt
    cruise = (walk["speed"][1:] == 1.2) & (walk["speed"][:-1] == 1.2)
    assert cruise.sum() > 1000
    v = measured[cruise]
    assert (v.max() - v.min()) / 1.2 < 0.01, (v.min(), v.max())


def _slide(walk, cruise_speed):
    """The planted feet's mean world speed over the cruise, as shares of the body's."""
    dt = walk["dt"]
    cruise = walk["speed"] == cruise_speed
    ratios = []
    for side in ("left", "right"):
        feet = walk[side]  # (frames, 2 joints, 3)
        low = feet[:, :, 1].argmin(axis=1)
        lowest = feet[np.arange(len(feet)), low]
        contact = lowest[:, 1] <= lowest[:, 1].min() + 0.02
        speed = np.linalg.norm(np.diff(lowest[:, [0, 2]], axis=0), axis=1) / dt
        sel = contact[1:] & contact[:-1] & cruise[1:]
        assert sel.sum() > 100
        ratios.append(speed[sel].mean() / cruise_speed)
    return ratios


def test_feet_do_not_slide(walk, capsys):
    ratios = _slide(walk, 1.2)
    with capsys.disabled():
        print(f"\n  hw2 foot sliding over the cruise: {100 * ratios[0]:.2f}% (left), {100 * ratios[1]:.2f}% "
              f"(right) of the body's speed")
    assert max(ratios) < 0.05


def test_the_guy_runs_when_fast(walk, capsys):
    """With a cruise of 3 m/s the guy runs (the run's share follows the speed: 0 at a walk,
    1 from 0.7 of the run's stride speed) and his planted feet still stay put; at the shipped
    1.2 m/s he walks."""
    assert max(walk["run_share"]) == 0.0   # 1.2 m/s: below the blend band (1.5 to 2.1 m/s)
    run = _record(["entities.guy.path_walk.speed=3.0"])
    share, speed = np.array(run["run_share"]), run["speed"]
    assert np.all(share[speed <= 1.5] == 0.0) and np.allclose(share[speed >= 2.1], 1.0)
    mid = (speed > 1.6) & (speed < 2.0)
    assert mid.sum() > 5
    assert np.allclose(share[mid], (speed[mid] - 1.5) / 0.6, atol=1e-6)
    ratios = _slide(run, 3.0)
    with capsys.disabled():
        print(f"\n  hw2 running at 3 m/s, foot sliding: {100 * ratios[0]:.2f}% (left), {100 * ratios[1]:.2f}% (right)")
    assert max(ratios) < 0.05


def test_heading_turns_smoothly(walk):
    h = np.unwrap(walk["heading"])
    assert np.degrees(np.abs(np.diff(h))).max() < 3.0
    end = walk["spline"].derivative(float(walk["spline"].segments))
    assert np.isclose(walk["heading"][-1], np.arctan2(end[0], end[2]), atol=1e-6)  # no spin at the end


def write_scene(tmp_path, points_text=None, **path_walk):
    if points_text is not None:
        (tmp_path / "p.txt").write_text(points_text)
        path_walk.setdefault("points", str(tmp_path / "p.txt"))
    items = ", ".join(f"{k}: {v}" for k, v in path_walk.items())
    (tmp_path / "s.yaml").write_text(
        "plugins: [hw2]\nentities:\n  - name: guy\n    character: {model: " + str(ROOT / "assets/lowpoly_guy.glb")
        + "}\n    path_walk: {" + items + "}\n")
    return str(tmp_path / "s.yaml")


@pytest.mark.parametrize("points, extra, needles", [
    ("0 0 0\n", {}, ["p.txt: a path needs at least 2 distinct points, found 1"]),
    ("0 0 0\n1 0 one\n", {}, ["p.txt:2:", "expected three numbers"]),
    ("0 0 0\n1 0 nan\n", {}, ["p.txt:2:", "NaN"]),
    ("0 0 0\n5 0 0\n", {"speed": 0}, ["s.yaml:5:", "cruise speed must be above 0"]),
    ("0 0 0\n2 0 0\n", {"ease_in": 3, "ease_out": 3}, ["s.yaml:5:", "overlap"]),
])
def test_bad_paths(tmp_path, points, extra, needles):
    scene = write_scene(tmp_path, points, **extra)
    assert_one_line_error(engine("run", scene, "--no-render", "--frames", "2"), *needles)


def test_repeated_points_are_skipped_with_a_warning(tmp_path, caplog):
    from engine.assets.path_points import load_points

    (tmp_path / "p.txt").write_text("# a comment\n0 0 0\n0 0 0\n3 0 0  # trailing\n3 0 4\n")
    with caplog.at_level(logging.WARNING, logger="engine"):
        pts = load_points(tmp_path / "p.txt")
    assert len(pts) == 3 and "p.txt:3: point repeats" in caplog.text


def test_plot_command(tmp_path):
    out = tmp_path / "plot.png"
    proc = engine("plot", "games/hw2.yaml", str(out), "--seconds", "4")
    assert proc.returncode == 0, proc.stderr
    from PIL import Image

    img = Image.open(out)
    assert img.size == (1500, 480)
    assert_one_line_error(engine("plot", "games/empty.yaml", str(tmp_path / "e.png")), "nothing to plot")


def test_set_changes_the_walk(tmp_path):
    out = tmp_path / "d.jsonl"
    proc = engine("run", "games/hw2.yaml", "--no-render", "--seconds", "4", "--dump-state", str(out),
                  "--set", "entities.guy.path_walk.speed=1.5", "--set", "entities.guy.path_walk.ease=sine")
    assert proc.returncode == 0, proc.stderr
    import json

    last = json.loads(out.read_text().splitlines()[-1])
    assert last["metrics"]["speed"] == pytest.approx(1.5)
    # sine ease over 1.5 s at 1.5 m/s covers 1.125 m, then 2.5 s of cruise
    assert last["metrics"]["arc_length"] == pytest.approx(1.125 + 2.5 * 1.5, abs=1e-6)
