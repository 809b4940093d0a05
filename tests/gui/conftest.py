"""GUI tests: the real editor under Xvfb, driven by the ImGui test engine the way a person does."""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from lighteditor.util.resources import presets_dir, shaders_dir

# The gui marker is given by folder in tests/conftest.py: a collection hook here would see every test.


@pytest.fixture(autouse=True)
def display_required() -> None:
    # CI runs these under xvfb-run; a missing display is a broken set-up, not a reason to skip.
    assert os.environ.get("DISPLAY"), "the GUI tests need a display: run them under xvfb-run (scripts/test does)"


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A folder with copies of the shipped presets and shaders; the editor's settings live in it too."""
    shutil.copytree(presets_dir(), tmp_path / "presets")
    shutil.copytree(shaders_dir(), tmp_path / "shaders")
    monkeypatch.setenv("LIGHTEDITOR_CONFIG_DIR", str(tmp_path / "config"))
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def editor(workdir: Path) -> Callable:
    """editor(name="tutorial20.json", window=TEST_WINDOW, **options): the editor on one of the workdir's copies of
    the shipped presets in a window of that size (EditorApp's other arguments as keywords), to be run by drive or
    run_until_the_app_quits."""
    from gui_steps import TEST_WINDOW, in_window

    from lighteditor.editor.app import EditorApp

    def open_editor(name: str = "tutorial20.json", window: tuple[int, int] = TEST_WINDOW,
                    **options: object) -> EditorApp:
        return in_window(EditorApp(workdir / "presets" / name, **options), window)

    return open_editor


@pytest.fixture
def drive() -> Callable:
    """drive(app, test): run the editor with the test engine calling test(ctx) once it is up."""
    from gui_steps import patient
    from imgui_bundle.immapp import testing

    def run(app, test: Callable) -> None:
        patient(app.runner_params)
        # raise_on_error (the default): an item the engine cannot find fails the test.
        testing.run(test_function=test, runner_params=app.runner_params, add_ons_params=app.add_ons,
                    raise_on_error=True)

    return run
