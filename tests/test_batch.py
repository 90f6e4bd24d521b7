"""`engine batch`: sweeps and job lists expand in file order; every job runs exactly as
`engine run --no-render` (byte-identical dumps); failures of any kind stay with their job;
scene-test folders pass or fail per file; the Ray backend gives the local backend's results."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import ROOT, assert_one_line_error, engine

from engine.batch.jobs import load_jobs_file

PENDULUM = ROOT / "games" / "pendulum.yaml"

SWEEP = f"""
sweep:
  scene: {PENDULUM}
  seconds: 0.25
  set:
    physics.substeps: [1, 2]
    physics.integrator: [rattle, rk4]
jobs:
  - {{name: chain, scene: {ROOT / "games" / "chain.yaml"}, frames: 10, set: ["chain.links=5"]}}
"""


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def results(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_sweep_expands_in_order_last_key_fastest(tmp_path):
    jobs = load_jobs_file(str(write(tmp_path / "jobs.yaml", SWEEP)))
    assert [j.set for j in jobs] == [
        ["physics.substeps=1", "physics.integrator=rattle"], ["physics.substeps=1", "physics.integrator=rk4"],
        ["physics.substeps=2", "physics.integrator=rattle"], ["physics.substeps=2", "physics.integrator=rk4"],
        ["chain.links=5"]]
    assert [j.name for j in jobs] == [None] * 4 + ["chain"]
    assert jobs[0].seconds == 0.25 and jobs[4].frames == 10


def test_jobs_run_exactly_as_engine_run(tmp_path):
    jobs = write(tmp_path / "jobs.yaml", SWEEP)
    out, dumps = tmp_path / "r.jsonl", tmp_path / "dumps"
    proc = engine("batch", str(jobs), "--workers", "2", "--out", str(out), "--dumps", str(dumps), timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "5 passed, 0 failed" in proc.stdout
    lines = results(out)
    assert [list(r) for r in lines] == [["name", "scene", "set", "ok", "error", "frames", "seconds", "metrics",
                                          "expect"]] * 5
    assert [r["frames"] for r in lines] == [15, 15, 15, 15, 10] and all(r["ok"] for r in lines)
    # job 3 against `engine run` with the same values: the same bytes, the same last metrics
    ref = tmp_path / "ref.jsonl"
    run = engine("run", str(PENDULUM), "--no-render", "--seconds", "0.25", "--set", "physics.substeps=2",
                 "--set", "physics.integrator=rk4", "--dump-state", str(ref))
    assert run.returncode == 0, run.stderr
    assert (dumps / "0003-pendulum.jsonl").read_bytes() == ref.read_bytes()
    assert lines[3]["metrics"] == json.loads(ref.read_text().splitlines()[-1])["metrics"]
    # different substeps give different physics: the sweep really applied its values
    assert lines[0]["metrics"] != lines[2]["metrics"]


FAULTY_PLUGIN = """
import os, signal, time
from engine.plugins import hookimpl

@hookimpl
def fixed_update(app, dt):
    mode = getattr(app.sections.get("fault"), "mode", None)
    if app.frame == 3 and mode == "raise":
        raise RuntimeError("boom")
    if app.frame == 3 and mode == "hang":
        if os.environ.get("FAULT_HANG_FIFO"):  # tell a waiting test this job now hangs
            with open(os.environ["FAULT_HANG_FIFO"], "w") as fifo:
                fifo.write("hanging")
        time.sleep(600)   # until killed (a --timeout or Ctrl-C), however slow the machine
    if app.frame == 3 and mode == "crash":
        os.kill(os.getpid(), signal.SIGSEGV)
    if app.frame == 3 and mode == "nan":
        from engine.components import Transform
        for _, tr in app.world.query(Transform):
            tr.position[1] = float("nan")
"""


def _faulty_scene(tmp_path: Path) -> Path:
    write(tmp_path / "faulty.py", FAULTY_PLUGIN + """
from dataclasses import dataclass

@dataclass
class Fault:
    mode: str = "none"

@hookimpl
def register_components(registry):
    registry.section("fault", Fault)
""")
    return write(tmp_path / "faulty.yaml", "plugins: [faulty.py]\nfault: {mode: none}\nentities:\n"
                 "  - {name: box, transform: {position: [0, 1, 0]}}\n")


def test_a_failing_job_never_stops_the_others(tmp_path):
    scene = _faulty_scene(tmp_path)
    jobs = write(tmp_path / "jobs.yaml", f"""
jobs:
  - {{name: fine, scene: faulty.yaml, frames: 5}}
  - {{name: raises, scene: faulty.yaml, frames: 5, set: ["fault.mode=raise"]}}
  - {{name: hangs, scene: faulty.yaml, frames: 5, set: ["fault.mode=hang"]}}
  - {{name: crashes, scene: faulty.yaml, frames: 5, set: ["fault.mode=crash"]}}
  - {{name: missing, scene: nowhere.yaml}}
  - {{name: typo, scene: {scene.name}, frames: 5, set: ["fault.mdoe=raise"]}}
  - {{name: nan, scene: faulty.yaml, frames: 5, set: ["fault.mode=nan"]}}
  - {{name: last, scene: faulty.yaml, frames: 7}}
""")
    out = tmp_path / "r.jsonl"
    proc = engine("batch", str(jobs), "--workers", "2", "--timeout", "5", "--out", str(out))
    assert proc.returncode == 1, proc.stderr
    by = {r["name"]: r for r in results(out)}
    assert list(by) == ["fine", "raises", "hangs", "crashes", "missing", "typo", "nan", "last"]
    assert by["fine"]["ok"] and by["last"]["ok"] and by["last"]["frames"] == 7
    assert "plugin 'faulty.py' raised RuntimeError in hook 'fixed_update' at frame 4: boom" in by["raises"]["error"]
    assert by["hangs"]["error"] == "timed out after 5 s"
    assert by["crashes"]["error"] == "worker died (SIGSEGV)"
    assert by["missing"]["error"].startswith(f"{jobs}:7: scene 'nowhere.yaml' not found (looked in {tmp_path}, ")
    assert "unknown key 'mdoe'" in by["typo"]["error"]
    assert "frame 4: entity 'box': transform.position holds a non-finite value" in by["nan"]["error"]
    assert by["nan"]["frames"] == 3  # the step that made it is not counted as done
    assert all(not r["ok"] and r["metrics"] is None for n, r in by.items() if n not in ("fine", "last"))
    assert "2 passed, 6 failed" in proc.stdout


def test_expectations_are_checked_on_the_jobs_own_frames(tmp_path):
    jobs = write(tmp_path / "jobs.yaml", f"""
jobs:
  - name: holds
    scene: {PENDULUM}
    frames: 30
    expect:
      - {{at: all, value: metrics.constraint_error, max: 1.0e-9}}
      - {{at: last, value: entities.bob.position.0, max: 0.5}}
  - name: fails
    scene: {PENDULUM}
    frames: 30
    expect:
      - {{at: all, value: entities.bob.position.0, min: 0.49}}
""")
    out = tmp_path / "r.jsonl"
    proc = engine("batch", str(jobs), "--workers", "1", "--out", str(out))
    assert proc.returncode == 1
    holds, fails = results(out)
    assert holds["ok"] and [r["ok"] for r in holds["expect"]] == [True, True]
    assert not fails["ok"] and fails["error"] is None
    # released at rest from x = 0.5, the bob passes below 0.49 at a frame the line names
    failure = fails["expect"][0]["failure"]
    assert failure.startswith("frame ") and "entities.bob.position.0 = 0.48" in failure


def test_a_folder_of_scene_tests_passes_or_fails_per_file(tmp_path):
    scenes = tmp_path / "proj" / "tests" / "scenes"
    scenes.mkdir(parents=True)
    write(tmp_path / "proj" / "pyproject.toml", "[project]\nname = 'proj'\n")
    (tmp_path / "proj" / "games").mkdir()
    write(tmp_path / "proj" / "games" / "box.yaml", (ROOT / "games" / "empty.yaml").read_text())
    write(scenes / "a_good.yaml", "scene: games/box.yaml\nframes: 3\nexpect:\n"
          "  - {at: all, value: entities.box.position.1, approx: 0.4, tol: 1.0e-12}\n")
    write(scenes / "b_bad.yaml", "scene: games/box.yaml\nframes: 3\nexpect:\n"
          "  - {at: last, value: entities.box.position.1, approx: 9.0}\n")
    write(scenes / "c_broken.yaml", "scene: games/box.yaml\nexpcet: []\n")
    proc = engine("batch", str(scenes), "--workers", "2")
    assert proc.returncode == 1
    lines = proc.stdout.splitlines()
    assert f"PASS {scenes / 'a_good.yaml'}" in lines
    assert any(line.startswith(f"FAIL {scenes / 'b_bad.yaml'}: frame 3: entities.box.position.1 = 0.4")
               for line in lines)
    assert any(line.startswith(f"FAIL {scenes / 'c_broken.yaml'}: ") and "unknown key 'expcet'" in line
               for line in lines)
    assert lines[-1] == "1 passed, 2 failed"


def test_the_projects_own_scene_tests_pass_as_a_batch():
    proc = engine("batch", str(ROOT / "tests" / "scenes"), "--workers", "2")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.splitlines()[-1].endswith(" passed, 0 failed")


@pytest.mark.parametrize(("text", "needle"), [
    ("", "the jobs file is empty"),
    ("jobs: []\n", "the jobs file has no jobs"),
    ("jobs:\n  - {scene: a.yaml, secs: 2}\n", "unknown key 'secs'"),
    ("jobs:\n  - {scene: a.yaml, seconds: 1, frames: 3}\n", "give one, not both"),
    ("sweep: {scene: a.yaml, set: {physics.substeps: []}}\n", "no values to sweep"),
])
def test_a_bad_jobs_file_is_one_line(tmp_path, text, needle):
    jobs = write(tmp_path / "jobs.yaml", text)
    assert_one_line_error(engine("batch", str(jobs)), "jobs.yaml", needle)


def test_bad_arguments_are_one_line(tmp_path):
    assert_one_line_error(engine("batch", str(tmp_path / "none.yaml")), "none.yaml", "jobs file not found")
    jobs = write(tmp_path / "jobs.yaml", SWEEP)
    assert_one_line_error(engine("batch", str(jobs), "--workers", "0"), "--workers must be 1 or more")
    assert_one_line_error(engine("batch", str(jobs), "--address", "x:1"), "--address is for --backend ray")


def test_scene_tests_run_under_pytest_xdist(tmp_path):
    pytest.importorskip("xdist")
    proj = tmp_path / "proj"
    (proj / "tests" / "scenes").mkdir(parents=True)
    write(proj / "pytest.ini", "[pytest]\ntestpaths = tests\n")
    write(proj / "tests" / "conftest.py", 'pytest_plugins = ["engine.run.scenetest"]\n')
    for i in range(3):
        write(proj / "tests" / "scenes" / f"s{i}.yaml", f"scene: {ROOT / 'games' / 'empty.yaml'}\nframes: {i + 1}\n"
              "expect:\n  - {at: last, value: entities.box.position.1, approx: 0.4, tol: 1.0e-12}\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", "pytest", "-n", "2", "-q", "-p", "no:cacheprovider"], cwd=proj,
                          env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "3 passed" in proc.stdout


def test_ray_backend_gives_the_local_results(tmp_path):
    pytest.importorskip("ray")
    jobs = write(tmp_path / "jobs.yaml", SWEEP)
    runs = {}
    for backend in ("local", "ray"):
        out, dumps = tmp_path / f"{backend}.jsonl", tmp_path / backend
        proc = engine("batch", str(jobs), "--backend", backend, "--workers", "2", "--out", str(out),
                      "--dumps", str(dumps), timeout=300)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        runs[backend] = results(out), {p.name: p.read_bytes() for p in sorted(dumps.iterdir())}
    (local, local_dumps), (ray, ray_dumps) = runs["local"], runs["ray"]
    for a, b in zip(local, ray, strict=True):  # only the wall time may differ
        a.pop("seconds"), b.pop("seconds")
        assert json.dumps(a) == json.dumps(b)
    assert len(local_dumps) == 5 and local_dumps == ray_dumps


def test_ctrl_c_stops_the_workers_and_still_writes_every_line(tmp_path):
    """Ctrl-C while a job is mid-run: the batch stops it, removes its half-written dump,
    writes a line for every job and exits 130. The test interrupts only once the job
    says (through a FIFO) that it is hanging at frame 3, so it holds under any load."""
    import select
    import signal

    _faulty_scene(tmp_path)
    jobs = write(tmp_path / "jobs.yaml", """
jobs:
  - {name: hangs, scene: faulty.yaml, frames: 5, set: ["fault.mode=hang"]}
  - {name: never, scene: faulty.yaml, frames: 5}
""")
    out, dumps, fifo = tmp_path / "r.jsonl", tmp_path / "dumps", tmp_path / "hanging.fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)   # open before the job can write
    env = dict(os.environ, PYTHONPATH=str(ROOT), FAULT_HANG_FIFO=str(fifo))
    proc = subprocess.Popen([sys.executable, "-m", "engine.cli", "batch", str(jobs), "--workers", "1",
                             "--out", str(out), "--dumps", str(dumps)], env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            # Ctrl-C as a terminal gives it, even where this test runs in a background job
                            # (which starts with SIGINT ignored, and Python then keeps it ignored)
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        said = b""
        while not said:   # wait for the job's word (a select on the FIFO, not a guessed sleep)
            ready, _, _ = select.select([reader], [], [], 1.0)
            said = os.read(reader, 64) if ready else b""
            assert said or proc.poll() is None, "the batch ended before its job hung: " + proc.stderr.read()
        assert said == b"hanging"
        assert [p.name for p in dumps.iterdir()][0].startswith(".0000-hangs.jsonl")  # its dump half-written
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        os.close(reader)
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, stderr
    lines = results(out)
    assert [r["error"] for r in lines] == ["not run: the batch was interrupted"] * 2
    assert not any(dumps.iterdir())  # no half-written dump is left behind
    assert "0 passed, 2 failed" in stdout


def test_progress_bar_only_on_a_terminal(tmp_path):
    import fcntl
    import pty
    import struct
    import termios

    jobs = write(tmp_path / "jobs.yaml", f"jobs:\n  - {{scene: {PENDULUM}, frames: 2}}\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "engine.cli", "batch", str(jobs), "--workers", "1"]
    plain = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert plain.returncode == 0 and plain.stderr == ""
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a 100-column terminal
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=follower)
    os.close(follower)  # read while it runs: the child holds the only other end
    seen = b""
    try:
        while chunk := os.read(leader, 4096):
            seen += chunk
    except OSError:  # the terminal closed: everything was read
        pass
    os.close(leader)
    assert proc.wait(timeout=120) == 0
    assert b"1/1" in seen and b"job" in seen
