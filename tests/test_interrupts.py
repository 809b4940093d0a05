"""Ctrl+C and SIGTERM still stop a render when their exception is lost in a ctypes callback.

CI saw it: Ctrl+C landed while llvmlite (numba compiling the culling kernels) ran a ctypes callback,
the KeyboardInterrupt was printed and dropped there, and a 5000-frame video rendered to its end.
"""

from __future__ import annotations

import ctypes
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from lighteditor.cli import commands as cli
from lighteditor.output.jobs import RenderSettings, plan, run_job
from lighteditor.util import interrupts
from lighteditor.util.resources import default_preset

TUTORIAL = default_preset()


@pytest.fixture
def handlers():
    signals = (signal.SIGINT, *interrupts.ENDING)
    saved = {signum: signal.getsignal(signum) for signum in signals}
    for signum in signals:  # as a terminal starts a process, whoever started the tests (nohup ignores SIGHUP)
        signal.signal(signum, signal.SIG_DFL)
    interrupts.stop_here()
    yield
    for signum, handler in saved.items():
        signal.signal(signum, handler)
    interrupts.forget()


def lose_in_a_ctypes_callback(signum: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """Deliver `signum` inside a ctypes callback, where its handler's exception is printed and dropped."""
    dropped: list[BaseException | None] = []
    monkeypatch.setattr(sys, "unraisablehook", lambda unraisable: dropped.append(unraisable.exc_value))

    @ctypes.CFUNCTYPE(None)
    def callback() -> None:
        signal.raise_signal(signum)  # the handler runs here and raises into ctypes

    callback()  # returns normally: that is the bug's precondition
    monkeypatch.undo()
    assert len(dropped) == 1 and isinstance(dropped[0], KeyboardInterrupt)


def test_a_lost_ctrl_c_stops_the_next_frame(handlers, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    jobs, failed = plan([(TUTORIAL, tmp_path / "clip.png")], RenderSettings(size=(32, 20), frames=50))
    assert failed == [] and len(jobs) == 1
    lose_in_a_ctypes_callback(signal.SIGINT, monkeypatch)
    assert interrupts.heard() and not interrupts.terminated()
    with pytest.raises(KeyboardInterrupt):
        run_job(jobs[0])  # the frame loop reads the flag before its first frame
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("signum", "code", "line"), [(signal.SIGINT, 130, "lighteditor: interrupted"),
                                                      (signal.SIGTERM, 143, "lighteditor: terminated")])
def test_a_lost_signal_stops_render_with_its_exit_code(handlers, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                       capsys: pytest.CaptureFixture[str],
                                                       signum: int, code: int, line: str):
    lose_in_a_ctypes_callback(signum, monkeypatch)
    assert cli.main(["render", str(TUTORIAL), "-o", str(tmp_path / "still.png"), "--size", "32x20"]) == code
    assert capsys.readouterr().err.strip().splitlines()[-1] == line
    assert list(tmp_path.iterdir()) == []


def test_a_signal_lost_in_a_stills_one_frame_still_sets_the_exit_code(handlers, tmp_path: Path,
                                                                       monkeypatch: pytest.MonkeyPatch,
                                                                       capsys: pytest.CaptureFixture[str]):
    # the frame loop reads the flag before each frame: a still's one frame (numba compiling in it) exited 0
    from lighteditor.gpu.renderer import Renderer

    draw = Renderer.draw
    lost = []

    def losing_once(self, *args, **kwargs):  # the real draw, after a SIGTERM lost as in a numba compile
        if not lost:
            lost.append(True)
            with monkeypatch.context() as inner:
                lose_in_a_ctypes_callback(signal.SIGTERM, inner)
        return draw(self, *args, **kwargs)

    monkeypatch.setattr(Renderer, "draw", losing_once)
    assert cli.main(["render", str(TUTORIAL), "-o", str(tmp_path / "still.png"), "--size", "32x20",
                     "--method", "forward"]) == 143
    assert lost and capsys.readouterr().err.strip().splitlines()[-1] == "lighteditor: terminated"



@pytest.mark.parametrize("broken", [SystemError("CPUDispatcher(<function leave_out>) returned a result with an "
                                                "exception set"), ValueError("a value the signal cut short")])
def test_a_signal_that_breaks_a_kernels_dispatch_ends_as_the_signal(handlers, tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch,
                                                                    capsys: pytest.CaptureFixture[str],
                                                                    broken: Exception):
    # Issue 24: Ctrl+C landing as numba's dispatcher boxed a kernel's result came out as that SystemError (or as
    # whatever the interrupted code raised next), exit 1 and a traceback: the flag the handler left decides.
    from lighteditor.gpu.renderer import Renderer

    def breaking(self, *args, **kwargs):
        interrupts.remember(signal.SIGINT)  # what the handler leaves, its KeyboardInterrupt lost in the dispatch
        raise broken

    monkeypatch.setattr(Renderer, "draw", breaking)
    assert cli.main(["render", str(TUTORIAL), "-o", str(tmp_path / "still.png"), "--size", "32x20",
                     "--method", "forward"]) == 130
    assert capsys.readouterr().err.strip().splitlines() == ["lighteditor: interrupted"]
    assert list(tmp_path.iterdir()) == []

# Before lighteditor.cli.entry, the command's first import loaded numpy and jsonschema before any handler was
# installed: a Ctrl+C then printed Python's traceback or killed it silently. The stop lands while numpy imports.
_STOP_WHILE_IMPORTING = ("import os, signal, sys\n"
                         "class StopAtNumpy:\n"
                         "    def find_spec(self, name, path=None, target=None):\n"
                         "        if name == 'numpy':\n"
                         "            os.kill(os.getpid(), getattr(signal, sys.argv.pop(1)))\n"
                         "for name in ('SIGINT', 'SIGTERM', 'SIGHUP'):\n"
                         "    signal.signal(getattr(signal, name), signal.SIG_DFL)\n"
                         "sys.meta_path.insert(0, StopAtNumpy())\n"
                         "import runpy\n"
                         "runpy.run_module('lighteditor', run_name='__main__')\n")


@pytest.mark.parametrize(("name", "code", "word"), [("SIGINT", 130, "interrupted"), ("SIGTERM", 143, "terminated")])
def test_a_stop_while_the_command_is_still_importing_is_one_line(name: str, code: int, word: str):
    result = subprocess.run([sys.executable, "-c", _STOP_WHILE_IMPORTING, name, "validate", str(TUTORIAL)],
                            capture_output=True, text=True, timeout=120)
    assert (result.returncode, result.stderr, result.stdout) == (code, f"lighteditor: {word}\n", "")


INTERRUPT_POINTS = 12  # moments of one render, from its imports to its last frames


def test_ctrl_c_at_any_point_of_a_render_ends_interrupted_with_130(tmp_path: Path):
    """Issue 24: 1 in 18 Ctrl+Cs during a long render landed inside a numba kernel's dispatch and came out as
    SystemError ('CPUDispatcher(<function leave_out>) returned a result with an exception set'), exit 1."""
    import os
    import time

    from signal_children import lighteditor_command

    from lighteditor.util.resources import presets_dir

    args = ["render", str(presets_dir() / "grid64.json"), "-o", str(tmp_path / "g.png"), "--size", "480x300",
            "--frames", "400"]
    seen = []
    for k in range(0, INTERRUPT_POINTS, 2):  # two renders at a time, stopped 0.35 s apart: half the wall time
        pair = [subprocess.Popen(lighteditor_command(*args[:3], str(tmp_path / f"g{j}.png"), *args[4:]),
                                 start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                for j in range(2)]  # each its own frames
        started = time.monotonic()
        stopped = []
        for j, process in enumerate(pair):
            # spread over start-up, the first frame's choosing and binning, the frames; from 0.5 s: under
            # coverage.py (scripts/coverage) a SIGINT within its start-up in the child is lost, and the stop
            # while importing is tested above
            time.sleep(max(0.0, started + 0.5 + 0.35 * (k + j) - time.monotonic()))
            stopped.append(process.poll() is None)
            os.kill(process.pid, signal.SIGINT)
        for j, (process, running) in enumerate(zip(pair, stopped, strict=True)):
            _, stderr = process.communicate(timeout=120)
            seen.append((k + j, running, process.returncode,
                         stderr.strip().splitlines()[-1:] if stderr.strip() else []))
    for k, running, code, last in seen:
        assert running, f"point {k}: the render had ended before the signal (make it longer)"
        assert code == 130 and last == ["lighteditor: interrupted"], (k, code, last)
