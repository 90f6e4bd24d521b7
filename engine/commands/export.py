"""`engine export SCENE --out RUN.glb [--seconds S | --frames N] [--dt DT] [--set K=V ...]
[--replay R]`: the run baked into one glTF binary that any viewer plays (three.js,
Blender, Godot, the browsers' model viewers), equal to the run's `--dump-state`: entity
nodes named after the entities, a character's model nodes named `ENTITY.JOINT`, and one
clip with a key per frame at the dump's times (frame 0, the scene as loaded, at t = 0).
The length is as `engine run` takes it, else the scene's own (as `engine plot`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from engine.errors import EngineError


def add_arguments(e: argparse.ArgumentParser) -> None:
    """The `export` command's arguments: the length, step, replay and overrides as `run`
    takes them (engine/commands/options.py)."""
    from engine.commands.options import add_dt, add_length, add_overrides, add_replay

    e.add_argument("scene", help="scene file (YAML)")
    e.add_argument("--out", required=True, metavar="RUN.glb", help="the .glb file to write")
    add_length(e, "simulated seconds to run (default: the scene's suggested length, or 10 s)")
    add_dt(e)
    add_replay(e)
    add_overrides(e)


def run(args: argparse.Namespace) -> int:
    from engine.core.output import write_atomic
    from engine.run.app import App, replay_feed
    from engine.run.gltf_export import run_glb
    from engine.run.length import given_steps, suggested_seconds
    from engine.run.record import record

    if not args.out.lower().endswith(".glb"):
        raise EngineError("export writes glTF binary: give an --out ending in .glb", args.out)
    app = App.load(args.scene, args.set, dt=args.dt)
    replay = feed = None
    if args.replay:
        replay, feed = replay_feed(app, args.replay, args.scene)
    frames = given_steps(app.dt, args.frames, args.seconds, replay)
    if frames is None:
        frames = round(suggested_seconds(app) / app.dt)
    rec = record(app, frames, feed, progress="export")
    data = run_glb(rec, generator=f"engine export {Path(args.scene).name}")
    try:
        write_atomic(args.out, data)
    except OSError as exc:
        raise EngineError(f"cannot write: {exc.strerror or exc}", args.out) from None
    joints = sum(len(rec.looks[name].model.skeleton) for name in rec.skeletons)
    print(f"wrote {args.out}: {len(rec.looks)} entities, {joints} character nodes, "
          f"{len(rec.times)} keys ({frames} steps of {app.dt:.6g} s), {len(data) / 1e6:.2f} MB")
    return 0
