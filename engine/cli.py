"""`engine ...`: the command line (a contract, see docs/design.md). Bad input exits 2 with one
`error: FILE:LINE: what is wrong` line; an internal failure exits 1.

Each command is one entry of COMMANDS: its help line, the function adding its arguments
and the function running it. Global options (GLOBAL_OPTIONS) go before or after it."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass

from engine.commands.options import (
    add_dt,
    add_length,
    add_overrides,
    add_replay,
    positive_float,
    positive_int,
    window_size,
)
from engine.errors import EngineError, PluginError, StateError

LOG_LEVELS = ("debug", "info", "warning", "error")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as for any other bad input
        print(f"error: arguments: {message} (see '{self.prog} --help')",
              file=sys.stderr)
        sys.exit(2)


def _global_options(default) -> argparse.ArgumentParser:
    """The options every command takes, before the command or after it. After it they
    default to SUPPRESS, so the value given before the command (or the default) stands."""
    g = argparse.ArgumentParser(add_help=False)
    g.add_argument("--log-level", default=default, choices=LOG_LEVELS,
                   help="logging detail (before or after the command)")
    return g


def _run_options(r: argparse.ArgumentParser) -> None:
    """The options `run` and `view` share."""
    mode = r.add_mutually_exclusive_group()
    mode.add_argument("--headless", action="store_true", help="render offscreen through EGL")
    mode.add_argument("--no-render", action="store_true", help="simulate only, no OpenGL")
    add_length(r)
    add_dt(r)
    add_replay(r)
    r.add_argument("--record", metavar="FILE", help="record input to a replay file")
    r.add_argument("--dump-state", metavar="FILE", help="write the state of every frame (JSONL)")
    r.add_argument("--screenshot", metavar="FILE", help="save the last frame as PNG")
    add_overrides(r)
    r.add_argument("--size", type=window_size, metavar="WxH", help="window size in pixels")
    r.add_argument("--video", metavar="OUT.mp4|OUT.gif", help="record the rendered frames (complete or absent)")
    r.add_argument("--video-fps", type=positive_float, metavar="N",
                   help="video frames per second (default: the simulation's rate; a GIF at most 50)")


# ---- each command: its arguments, then what it does ----

def _run_args(r: argparse.ArgumentParser) -> None:
    r.add_argument("scene", help="scene file (YAML)")
    _run_options(r)
    r.add_argument("--watch", action="store_true",
                   help="reload the scene, its plugins and the shaders when their files change")


def _run(args) -> int:
    from engine.run.app import App

    app = App.load(args.scene, args.set, dt=args.dt)
    watch = None
    if args.watch:
        def watch():
            return App.load(args.scene, args.set, dt=args.dt)
    return _run_app(app, args, watch)


def _view_args(vw: argparse.ArgumentParser) -> None:
    vw.add_argument("model", help=".gltf, .glb, .x or .bvh file")
    vw.add_argument("--clip", help="clip name or index to play (default: the first)")
    vw.add_argument("--skinning", choices=["linear", "dqs"], default="linear",
                    help="linear blend or dual-quaternion skinning (K switches it live)")
    _run_options(vw)


def _view(args) -> int:
    from engine.assets import load_model
    from engine.commands.view import view_lines, view_scene
    from engine.run.app import App
    from engine.scene import load as scene_mod

    load_model(args.model)  # a bad model fails here, with its own message
    data, lines = view_scene(args.model, args.clip, args.skinning), view_lines(args.model)
    for item in args.set:
        scene_mod.apply_override(data, lines, item)
    return _run_app(App.from_data(args.model, data, lines, dt=args.dt), args, None)


def _run_app(app, args, watch) -> int:
    """Run a loaded app with the run options (`run` and `view`)."""
    from engine.run.runner import RunOptions, run

    opts = RunOptions(headless=args.headless, no_render=args.no_render,
                      frames=args.frames, seconds=args.seconds, replay=args.replay,
                      record=args.record, dump_state=args.dump_state,
                      screenshot=args.screenshot, size=args.size, video=args.video,
                      video_fps=args.video_fps, watch=watch)
    if not (opts.headless or opts.no_render):
        from engine.graphics.display import has_display

        if not has_display():
            from engine.run.runner import offscreen_instead

            print(offscreen_instead(app, opts), file=sys.stderr)
    run(app, opts)
    return 0


def _validate_args(v: argparse.ArgumentParser) -> None:
    v.add_argument("scene")
    add_overrides(v)


def _validate(args) -> int:
    from engine import plugins as pm
    from engine.run.app import App

    app = App.load(args.scene, args.set)
    names = [n for n in app.plugins.names() if n not in pm.BUILTIN_NAMES]
    print(f"ok: {args.scene}: {len(app.scene.entities)} entities, "
          f"plugins: {', '.join(names) or 'none'}")
    return 0


def _plugins_args(pg: argparse.ArgumentParser) -> None:
    pg.add_argument("scene", nargs="?", help="a scene: list its own plugins and the stages of its fixed step")
    add_overrides(pg)


def _plugins(args) -> int:
    from engine import plugins as pm

    scene = args.scene
    plugins = pm.Plugins()
    own: list[str] = []
    schedule = None
    if scene is not None:  # the scene's plugins load as a run loads them (errors and all)
        from engine.run.app import App

        app = App.load(scene, args.set)
        own = [n for n in app.scene.plugins if n not in pm.installed()]
        plugins = app.plugins
        schedule = app.schedule.describe()
    for name in pm.BUILTINS:
        plugins.register(pm.load_module(name), name)
    for name, ep in sorted(pm.installed().items()):
        try:
            plugins.register(ep.load(), name)
        except Exception as exc:  # a broken plugin is listed, not fatal
            print(f"{name}: cannot load ({type(exc).__name__}: {exc})")
    builtin = {*pm.BUILTIN_NAMES, *pm.BUILTINS}   # a scene's run registers them by name, this list by module
    for name, hooks in pm.describe(plugins):
        kind = "builtin" if name in builtin else f"scene {scene}" if name in own else "entry point"
        print(f"{name} ({kind}): {', '.join(hooks) or 'no hooks'}")
    if schedule is not None:
        print(f"schedule of {scene} (each fixed step, in this order):")
        print("\n".join("  " + line for line in schedule))
        from engine.builtins.physics import PhysicsState

        if app.resources.get(PhysicsState) is not None:   # the physics step's own stages (engine.physics.step)
            from engine.physics.step import describe

            print("physics step (in the simulate stage, each fixed step):")
            print("\n".join("  " + line for line in describe(app.resources[PhysicsState].substeps)))
    return 0


def _model_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", help=".gltf, .glb, .x or .bvh file")


def _inspect(args) -> int:
    from engine.assets import load_model
    from engine.commands.inspect import inspect_text

    print(inspect_text(load_model(args.model)))
    return 0


def _pose_args(po: argparse.ArgumentParser) -> None:
    _model_arg(po)
    po.add_argument("--clip", help="clip name or index (default: the rest pose)")
    po.add_argument("--times", default="0", help="clip-local times, comma separated (default 0)")
    po.add_argument("--loop", action="store_true", help="wrap times into the clip instead of clamping")
    po.add_argument("--json", metavar="OUT", help="write JSON here (default: standard output)")
    po.add_argument("--skinning", choices=["linear", "dqs"], default="linear",
                    help="linear blend or dual-quaternion skinning of the positions")
    po.add_argument("--morph", metavar="TARGET=W,...", help="morph target weights by name (extras.targetNames)")
    po.add_argument("--weight", type=float, default=1.0, help="the main clip's blend weight (default 1)")
    po.add_argument("--with", dest="with_", metavar="CLIP=W,...", help="clips blended with the main one")
    po.add_argument("--additive", metavar="CLIP=W,...", help="clips added as differences from their first frame")
    po.add_argument("--layer", action="append", default=[], metavar="CLIP@JOINT[=W]",
                    help="CLIP drives JOINT and everything below it (repeatable)")


def _pose(args) -> int:
    from engine.assets import load_model
    from engine.commands import pose

    times = pose.parse_times(args.times)
    blend = pose.parse_blend(args)
    report = pose.pose_report(load_model(args.model), args.clip, times, loop=args.loop, skinning=args.skinning,
                              morphs=pose.parse_weights("--morph", args.morph), blend=blend)
    pose.write(report, args.json)
    return 0


def _plot_args(pl: argparse.ArgumentParser) -> None:
    pl.add_argument("scene", help="scene file (YAML)")
    pl.add_argument("out", help="PNG file to write")
    pl.add_argument("--seconds", type=positive_float, help="simulated seconds (default: the scene's own)")
    add_dt(pl)
    add_replay(pl)
    add_overrides(pl)


def _plot(args) -> int:
    from engine.commands.plot import plot_scene
    from engine.run.app import App, replay_feed
    from engine.run.length import replay_steps

    app = App.load(args.scene, args.set, dt=args.dt)
    feed = None
    seconds = args.seconds
    if args.replay:
        replay, feed = replay_feed(app, args.replay, args.scene)
        if seconds is None:  # to the replay's last event, as `run` does
            seconds = replay_steps(replay) * app.dt
    frames = plot_scene(app, args.out, seconds, feed)
    print(f"wrote {args.out} ({frames} steps)")
    return 0


def _new_args(nw: argparse.ArgumentParser) -> None:
    nw.add_argument("name", help="the plugin's name (a Python identifier); the folder NAME/ is written")


def _new(args) -> int:
    from engine.commands.new import hint, new_project

    files = new_project(args.name)
    print(f"wrote {args.name}/: {', '.join(files)}")
    print(hint(args.name))
    return 0


def _batch_args(b: argparse.ArgumentParser) -> None:
    b.add_argument("jobs", help="jobs file (YAML), or a folder or glob of scene-test files")
    b.add_argument("--workers", type=positive_int, help="jobs at once (default: the number of cores)")
    b.add_argument("--backend", choices=["local", "ray"], default="local", help="process pool or Ray")
    b.add_argument("--address", help="a Ray cluster to connect to (with --backend ray)")
    b.add_argument("--out", metavar="FILE", help="results, one JSON line a job (JSONL)")
    b.add_argument("--dumps", metavar="DIR", help="keep every job's --dump-state file here")
    b.add_argument("--timeout", type=positive_float, metavar="S", help="seconds a job may take")


def _batch(args) -> int:
    from engine.commands.batch import batch

    if args.workers == 0:
        raise EngineError("--workers must be 1 or more", "engine batch")
    if args.address and args.backend != "ray":
        raise EngineError("--address is for --backend ray", "engine batch")
    return batch(args.jobs, args.workers, args.backend, args.address, args.out, args.dumps, args.timeout)


def _convert_args(c: argparse.ArgumentParser) -> None:
    c.add_argument("input", help=".x, .gltf, .glb or .bvh file")
    c.add_argument("output", help=".glb file to write")
    c.add_argument("--scale", type=positive_float, help="multiply a .bvh file's lengths (CMU: 0.056444)")


def _convert(args) -> int:
    from engine.assets import load_model
    from engine.assets.gltf_write import to_glb
    from engine.core.output import write_atomic
    from engine.run.progress import bar

    if not args.output.lower().endswith(".glb"):
        raise EngineError("convert writes glTF binary: give an output ending in .glb", args.output)
    with bar(3, "convert", unit="stage") as progress:  # read, encode, write
        model = load_model(args.input, args.scale)
        progress.update()
        data = to_glb(model, generator=f"engine convert {args.input}")
        progress.update()
        write_atomic(args.output, data)
        progress.update()
    print(f"wrote {args.output}: {len(model.skeleton)} nodes, {len(model.primitives)} meshes, "
          f"{len(model.clips)} clips")
    return 0


def _module(name: str) -> tuple[Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]:
    """The arguments and run functions of a command living in engine/commands/NAME.py (its
    `add_arguments(parser)` and `run(args)`), the module imported when they are called."""
    import importlib

    def arguments(p: argparse.ArgumentParser) -> None:
        importlib.import_module(f"engine.commands.{name}").add_arguments(p)

    def run(args: argparse.Namespace) -> int:
        return importlib.import_module(f"engine.commands.{name}").run(args)

    return arguments, run


@dataclass(frozen=True)
class Command:
    """One `engine NAME ...` command: its help line, its arguments and what it runs."""

    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


COMMANDS: dict[str, Command] = {  # in the order `engine --help` lists them
    "run": Command("run a scene (window, --headless or --no-render)", _run_args, _run),
    "validate": Command("check a scene; exit 0 or print the error, exit 2", _validate_args, _validate),
    "plugins": Command("list the installed plugins and the hooks each implements; with SCENE, also that "
                       "scene's own plugins and its frame schedule", _plugins_args, _plugins),
    "view": Command("look at a glTF, .x or .bvh model with the character keys", _view_args, _view),
    "inspect": Command("a model's joint tree, clips and meshes", _model_arg, _inspect),
    "pose": Command("world joint matrices and skinned positions at clip times", _pose_args, _pose),
    "plot": Command("run a scene without rendering and plot its curves and metrics", _plot_args, _plot),
    "new": Command("write a plugin project to start from: module, scene, replay, scene test, pyproject.toml",
                   _new_args, _new),
    "batch": Command("run a jobs file, or a folder or glob of scene tests, on many processes",
                     _batch_args, _batch),
    "convert": Command("convert a model (.x, .gltf, .glb, .bvh) to glTF binary (.glb)", _convert_args, _convert),
    "retarget": Command("retarget a BVH clip onto a skinned model and write it as .glb", *_module("retarget")),
    "export": Command("bake a run into one glTF binary (.glb) for any viewer", *_module("export")),
}


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command in COMMANDS, the global options before or after each."""
    p = _Parser(prog="engine", description="Character animation and physics engine.",
                parents=[_global_options("warning")])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    after = _global_options(argparse.SUPPRESS)
    for name, command in COMMANDS.items():
        command.arguments(sub.add_parser(name, help=command.help, parents=[after]))
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from engine.core.system import setup_logging

    setup_logging(args.log_level)
    try:
        return COMMANDS[args.command].run(args)
    except (EngineError, StateError, PluginError) as exc:
        return _report(exc, args)
    except BrokenPipeError:  # `engine pose ... | head`: the reader left, nothing is wrong
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def _report(exc: EngineError | StateError | PluginError, args) -> int:
    """Print an error as its one line (a traceback only under --log-level debug); the exit
    code: 2 for bad input, 1 for a run that failed."""
    debug = args.log_level == "debug"
    if isinstance(exc, EngineError) and exc.file is None:
        exc.file = (getattr(args, "scene", None) or getattr(args, "model", None)
                    or getattr(args, "input", None) or getattr(args, "jobs", None) or "engine")
    print(f"error: {exc}", file=sys.stderr)
    cause = exc.original if isinstance(exc, PluginError) else exc.__cause__
    if debug and cause is not None and not isinstance(exc, StateError):  # a plugin's failure
        import traceback

        traceback.print_exception(cause)
    elif isinstance(exc, PluginError):
        print("(run with --log-level debug for the traceback)", file=sys.stderr)
    return 2 if isinstance(exc, EngineError) else 1


if __name__ == "__main__":
    sys.exit(main())
