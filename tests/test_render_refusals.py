"""render refuses what cannot be meant, in one line, before anything renders or any folder is made."""

from __future__ import annotations

from pathlib import Path

import pytest

from lighteditor.cli.commands import main
from lighteditor.util.resources import default_preset

TUTORIAL = str(default_preset())


@pytest.mark.parametrize("length, words", [(["--frames", "1000001"], "--frames must be at most 1,000,000"),
                                           (["--duration", "1e9"], "60,000,000,000 frames; at most 1,000,000")])
def test_absurd_clip_lengths_are_refused(length, words, tmp_path: Path, capsys):
    assert main(["render", TUTORIAL, "-o", str(tmp_path / "a.png"), *length]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert list(tmp_path.iterdir()) == []


def test_a_missing_preset_is_named_and_no_empty_folder_is_made(tmp_path: Path, capsys):
    missing = tmp_path / "nonexist"
    out = tmp_path / "o8"
    assert main(["render", str(missing), "--out-dir", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"lighteditor: {missing}: no such file"]
    assert not out.exists()


@pytest.mark.gl
def test_when_every_preset_fails_it_does_not_say_the_others_were_written(tmp_path: Path, capsys):
    broken = tmp_path / "broken.json"
    broken.write_text("{")
    assert main(["render", str(broken), "--out-dir", str(tmp_path / "out"), "--size", "16x10"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == "lighteditor: 1 of 1 presets failed; nothing was written"
