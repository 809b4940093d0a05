"""render refuses what cannot be meant, in one line, before anything renders or any folder is made."""

from __future__ import annotations

from pathlib import Path

import pytest

from lighteditor.cli import main
from lighteditor.resources import default_preset

TUTORIAL = str(default_preset())


@pytest.mark.parametrize("length, words", [(["--frames", "1000001"], "--frames must be at most 1,000,000"),
                                           (["--duration", "1e9"], "60,000,000,000 frames; at most 1,000,000")])
def test_absurd_clip_lengths_are_refused(length, words, tmp_path: Path, capsys):
    assert main(["render", TUTORIAL, "-o", str(tmp_path / "a.png"), *length]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert list(tmp_path.iterdir()) == []
