"""A built wheel carries the shaders and presets: the installed package renders without the checkout."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

pytestmark = [pytest.mark.gl, pytest.mark.slow]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(out), str(ROOT)],
                   check=True, capture_output=True, timeout=300)
    (built,) = out.glob("lighteditor-*.whl")
    return built


def test_wheel_contains_shaders_presets_and_schema(wheel: Path):
    names = set(zipfile.ZipFile(wheel).namelist())
    for required in ("lighteditor/shaders/lighting.vs", "lighteditor/shaders/lighting.fs",
                     "lighteditor/presets/tutorial20.json", "lighteditor/presets/lighteditor-preset.schema.json",
                     *(f"lighteditor/interop/web/{name}" for name in ("page.html", "page.js", "page.css",
                                                                       "ground_point.glsl"))):
        assert required in names
    assert not any(name.startswith("tests/") for name in names)


def test_installed_wheel_renders_without_the_checkout(wheel: Path, tmp_path: Path):
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(site),
                    str(wheel)], check=True, capture_output=True, timeout=300)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {**os.environ, "PYTHONPATH": str(site)}
    code = ("import lighteditor, lighteditor.util.resources as r;"
            "print(lighteditor.__file__); print(r.shaders_dir()); print(r.default_preset())")
    shown = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=work,
                           check=True).stdout.split()
    assert all(line.startswith(str(site)) for line in shown), shown
    # The console script, from the installed package, on its own shipped preset.
    preset = site / "lighteditor" / "presets" / "tutorial20.json"
    out = work / "out.png"
    result = subprocess.run([str(site / "bin" / "lighteditor"), "render", str(preset), "-o", str(out),
                             "--size", "160x100"], capture_output=True, text=True, env=env, cwd=work)
    assert result.returncode == 0, result.stderr
    assert out.stat().st_size > 1000
    # the web page: its template and script from the package, its shaders from the package's shaders/
    page = work / "page.html"
    result = subprocess.run([str(site / "bin" / "lighteditor"), "export", str(preset), "--to", "html", "-o",
                             str(page)], capture_output=True, text=True, env=env, cwd=work)
    assert result.returncode == 0, result.stderr
    assert "#version 300 es" in page.read_text() and "lighteditorPage" in page.read_text()
