"""--cluster ray on a local Ray instance started here: each task a Ray worker with its own EGL context."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest

from lighteditor.cli.commands import main
from lighteditor.util.resources import default_preset, presets_dir

ray = pytest.importorskip("ray", reason="the ray extra (scripts/setup test installs it)")

TUTORIAL = default_preset()
STUDIO = presets_dir() / "studio.json"

pytestmark = [pytest.mark.gl, pytest.mark.slow]


@pytest.fixture(scope="module")
def local_ray() -> Iterator[None]:
    # One instance for the module: starting Ray costs about 10 s here.
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_a_batch_on_ray_writes_what_a_local_batch_writes(local_ray, tmp_path: Path, capsys):
    broken = tmp_path / "broken.json"
    doc = json.loads(TUTORIAL.read_text())
    doc["sun"]["direction"] = [0, 0, 0]
    broken.write_text(json.dumps(doc))
    args = [str(TUTORIAL), str(broken), str(STUDIO), "--size", "48x30", "--frames", "20", "--fps", "4"]
    assert main(["render", *args, "--out-dir", str(tmp_path / "local")]) == 1
    capsys.readouterr()
    # --jobs 3 cuts each 20-frame sequence into stretches of 8: several tasks per preset
    assert main(["render", *args, "--out-dir", str(tmp_path / "ray"), "--cluster", "ray", "--jobs", "3"]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines[-2].startswith(f"lighteditor: {broken}: sun.direction: ")
    assert lines[-1] == "lighteditor: 1 of 3 presets failed; the others were written"
    names = sorted(p.name for p in (tmp_path / "local").iterdir())
    assert len(names) == 40
    assert sorted(p.name for p in (tmp_path / "ray").iterdir()) == names  # no temporaries either
    for name in names:
        assert (tmp_path / "ray" / name).read_bytes() == (tmp_path / "local" / name).read_bytes(), name


def test_a_task_that_fails_on_its_node_is_reported(local_ray, tmp_path: Path, capsys):
    # The preset reads on the driver, but its texture is gone by the time the node renders it.
    texture = tmp_path / "ground.png"
    from PIL import Image

    Image.new("RGB", (4, 4), (200, 10, 10)).save(texture)
    doc = json.loads(TUTORIAL.read_text())
    doc["ground"]["texture"] = "ground.png"
    preset = tmp_path / "textured.json"
    preset.write_text(json.dumps(doc))

    from lighteditor.output.jobs import RenderSettings, plan
    from lighteditor.output.ray_backend import run_on_ray

    jobs, failed = plan([(preset, tmp_path / "out.png")], RenderSettings(size=(16, 10)), ship_presets=True)
    assert not failed
    texture.unlink()
    results = list(run_on_ray(jobs))
    assert len(results) == 1 and results[0].error is not None
    assert str(preset) in results[0].error and "ground.png" in results[0].error
    assert not (tmp_path / "out.png").exists()
