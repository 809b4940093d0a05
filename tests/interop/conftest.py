"""The node tools the interop tests run: installed by scripts/test (npm ci in tests/node), never skipped."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

NODE_DIR = Path(__file__).resolve().parent.parent / "node"


def node_tools() -> Path:
    if shutil.which("node") is None:
        pytest.fail("node is not installed: the interop tests need node and npm (Debian: apt-get install nodejs npm)")
    for package in ("gltf-validator", "three", "@gltf-transform/core", "@gltf-transform/functions"):
        if not (NODE_DIR / "node_modules" / package).is_dir():
            pytest.fail(f"tests/node/node_modules/{package} is missing: run bash scripts/test "
                        "(or: npm ci --prefix tests/node)")
    return NODE_DIR


def run_node(script: str, *args: str) -> str:
    folder = node_tools()
    result = subprocess.run(["node", str(folder / script), *args], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return result.stdout


def validate(paths: list[Path]) -> list[dict]:
    """The Khronos glTF Validator's counts and first messages, one dict per file."""
    return [json.loads(line) for line in run_node("validate.mjs", *map(str, paths)).splitlines()]


@pytest.fixture(scope="session")
def three_files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """three.gltf, three.glb and expected.json written by three.js's GLTFExporter."""
    folder = tmp_path_factory.mktemp("three")
    run_node("three_export.mjs", str(folder))
    return folder
