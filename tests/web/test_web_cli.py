"""`lighteditor export --to html` and `lighteditor bench --web` from the command line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from lighteditor.interop.html_export import html_page
from lighteditor.scene.presets import load_preset
from lighteditor.util.images import read_png
from lighteditor.util.resources import presets_dir

TUTORIAL = presets_dir() / "tutorial20.json"


def lighteditor(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lighteditor", *args], capture_output=True, text=True,
                          timeout=300, env={**os.environ, **(env or {})})


def test_export_to_html_writes_the_converters_page_and_refuses_other_names(tmp_path: Path):
    out = tmp_path / "chase.html"
    done = lighteditor("export", str(TUTORIAL), "--to", "html", "-o", str(out))
    assert done.returncode == 0, done.stderr
    assert out.read_text(encoding="utf-8") == html_page(load_preset(TUTORIAL), file_name="tutorial20.json")
    printed = lighteditor("export", str(TUTORIAL), "--to", "html")
    assert printed.returncode == 0 and printed.stdout == out.read_text(encoding="utf-8")
    for refused, why in ((["-o", str(tmp_path / "chase.json")], "give a .html or .htm file"),
                         (["-o", str(tmp_path / "c.html"), "--match-at", "2"], "applies to glTF only")):
        done = lighteditor("export", str(TUTORIAL), "--to", "html", *refused)
        assert done.returncode != 0 and why in done.stderr and done.stderr.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chase.html"]


def test_bench_web_prints_frame_times_and_page_sizes_and_takes_the_screenshot(tmp_path: Path):
    shot = tmp_path / "page.png"
    done = lighteditor("bench", "--web", "--smoke", "--screenshot", str(shot))
    assert done.returncode == 0, done.stderr
    assert "SwiftShader" in done.stdout and "| tutorial20 | 2 |" in done.stdout
    for path in presets_dir().glob("*.json"):
        if not path.name.endswith(".schema.json"):
            size = len(html_page(load_preset(path)).encode("utf-8"))
            assert f"| {path.stem} | {size:,} |" in done.stdout
    image = read_png(shot)
    assert image.shape == (600, 1100, 3) and len(np.unique(image.reshape(-1, 3), axis=0)) > 100
    assert lighteditor("bench", "--screenshot", str(shot)).returncode != 0  # the page's: needs --web


def test_a_browser_that_will_not_start_is_one_line_with_its_reason(tmp_path: Path):
    broken = tmp_path / "chromium"
    broken.write_text("#!/bin/sh\necho 'chromium: cannot start: no such profile' >&2\nexit 1\n")
    broken.chmod(0o755)
    done = lighteditor("bench", "--web", "--smoke", env={"LIGHTEDITOR_BROWSER": str(broken)})
    assert done.returncode != 0 and done.stderr.count("\n") == 1
    assert "bench --web: the browser closed" in done.stderr and "no such profile" in done.stderr
