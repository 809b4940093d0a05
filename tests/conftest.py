"""Fixtures shared by the tests: one EGL context per session, checked for GL errors around each test."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import moderngl
import pytest
from hypothesis import HealthCheck, settings

from lighteditor.gpu.context import headless_context, headless_current
from lighteditor.gpu.renderer import Renderer

# Property tests: bounded and the same on every run (no database, derandomised) unless HYPOTHESIS_PROFILE=explore.
settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True, database=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("explore", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

GUI_FOLDER = Path(__file__).parent / "gui"
GL_FIXTURES = {"gl_context", "session_renderer", "renderer"}


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Markers by what a test needs: `gui` for everything under tests/gui (a display, the editor), `gl` for
    every test that takes the GL context (a module may also mark itself), so that `-m "not gui"` runs all the
    rest and `-m gui` only the GUI tests."""
    for item in items:
        if GUI_FOLDER in Path(item.path).parents:
            item.add_marker(pytest.mark.gui)
        elif GL_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.gl)


@pytest.fixture(scope="session", autouse=True)
def own_config_folder(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A config folder for the session, for every test and the commands they start: the user's calibration,
    recent files and recovery files neither steer the tests nor receive theirs (a test may use a fresh one)."""
    folder = tmp_path_factory.mktemp("config")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("LIGHTEDITOR_CONFIG_DIR", str(folder))
        yield folder


@pytest.fixture(scope="session")
def gl_context() -> moderngl.Context:
    return headless_context()


@pytest.fixture(scope="session")
def session_renderer(gl_context: moderngl.Context) -> Iterator[Renderer]:
    renderer = Renderer(gl_context)
    yield renderer
    with headless_current():
        renderer.release()


@pytest.fixture
def renderer(session_renderer: Renderer) -> Iterator[Renderer]:
    """The session's renderer, with the moderngl test suite's discipline: no GL error before or after."""
    # Current for this test only: a GUI test cannot open a window while an EGL context is current.
    with headless_current() as ctx:
        assert ctx.error == "GL_NO_ERROR"
        yield session_renderer
        assert ctx.error == "GL_NO_ERROR"


@pytest.fixture
def high_light():
    """A factory: tutorial20's ground under one light `height` above it, swaying a little along x (at 8 up,
    smooth enough for a uniform mesh of 32 cells within 0.5 steps, at 16 up for 16 cells; at 2 up, not)."""
    from lighteditor.scene.model import Attenuation, Motion, PointLight
    from lighteditor.scene.presets import load_preset
    from lighteditor.util.resources import presets_dir

    def make(height: float = 8.0):
        from dataclasses import replace

        scene = load_preset(presets_dir() / "tutorial20.json")
        return replace(scene, point_lights=[PointLight("high", True, (1.0, 0.9, 0.8), 0.1, 0.9, (5.0, height, 8.0),
                                                       Attenuation(1.0, 0.05, 0.0),
                                                       Motion((1.0, 0.0, 0.0), 1.0, 0.5, 0.0))])

    return make
