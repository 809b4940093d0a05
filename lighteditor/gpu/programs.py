"""GLSL sources with injected #defines and #include, compiled into moderngl programs.

Defines go right after the #version line, followed by `#line 2` so that the driver's line numbers
still match the file. The k-th included file is numbered from line k * INCLUDE_LINES + 1 (and is
source string k): Mesa does not always report the source string of an error, the line always.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import moderngl

from lighteditor.util.errors import RenderError
from lighteditor.util.resources import shaders_dir

Defines = tuple[tuple[str, str], ...]

INCLUDE_LINES = 100000
_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')
# Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error ..."
_DRIVER_LINE = re.compile(r"^\s*(\d+)[:(](\d+)\)?")


class ShaderError(RenderError):
    """A shader failed to compile or link; `message` is the driver's text with file names resolved."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line


@dataclass
class ShaderSource:
    """One stage's source text after includes and defines, and the files it was built from."""

    text: str
    files: list[Path] = field(default_factory=list)

    def explain(self, driver_message: str) -> ShaderError:
        """Rewrite `0:12(5)` into `lighting.fs:12` and remember the first error's place."""
        lines, first_file, first_line = [], None, None
        for raw in driver_message.strip().splitlines():
            match = _DRIVER_LINE.match(raw)
            if match and int(match.group(2)) // INCLUDE_LINES < len(self.files):
                index, number = divmod(int(match.group(2)), INCLUDE_LINES)
                name = self.files[index].name
                if first_file is None:
                    first_file, first_line = name, number
                raw = f"{name}:{number}: {raw[match.end():].lstrip(':) ').strip()}"
            lines.append(raw)
        return ShaderError("\n".join(lines), first_file, first_line)


class ShaderLibrary:
    """Shader texts read once from a folder; a hot reload makes a fresh library and keeps the old
    one if the new texts fail to compile, so the last good program keeps drawing."""

    SUFFIXES = (".vs", ".fs", ".glsl")

    def __init__(self, directory: Path | None = None) -> None:
        self.directory = directory or shaders_dir()
        self._texts: dict[str, str] = {}

    def read(self, name: str) -> str:
        if name not in self._texts:
            self._texts[name] = (self.directory / name).read_text()
        return self._texts[name]

    def fresh(self) -> ShaderLibrary:
        return ShaderLibrary(self.directory)

    def files_state(self) -> dict[str, tuple[int, int]]:
        """(mtime, size) of every shader file, to notice edits."""
        state = {}
        for path in self.directory.iterdir():
            if path.suffix in self.SUFFIXES:
                try:
                    stat = path.stat()
                except OSError:
                    continue
                state[path.name] = (stat.st_mtime_ns, stat.st_size)
        return state


def load_source(name: str, defines: Defines = (), library: ShaderLibrary | None = None) -> ShaderSource:
    library = library or ShaderLibrary()
    source = ShaderSource("")
    body = _expand(name, library, source.files)
    version, _, rest = body.partition("\n")
    injected = "".join(f"#define {key} {value}\n" for key, value in defines)
    source.text = f"{version}\n{injected}#line 2 0\n{rest}"
    return source


def _expand(name: str, library: ShaderLibrary, files: list[Path]) -> str:
    number = len(files)
    files.append(library.directory / name)
    out = []
    for line_no, line in enumerate(library.read(name).splitlines(), start=1):
        match = _INCLUDE.match(line)
        if not match:
            out.append(line)
            continue
        included_number = len(files)
        included = _expand(match.group(1), library, files)
        first = included_number * INCLUDE_LINES + 1
        if included.startswith("#version"):
            included = included.partition("\n")[2]  # its #version line is line 1 of nothing
            first += 1
        out.append(f"#line {first} {included_number}")
        out.append(included)
        out.append(f"#line {number * INCLUDE_LINES + line_no + 1} {number}")
    return "\n".join(out)


def compile_program(ctx: moderngl.Context, vertex: str, fragment: str, defines: Defines = (),
                    library: ShaderLibrary | None = None) -> moderngl.Program:
    """Compile and link; raise ShaderError naming the file and line on failure."""
    try:
        vs = load_source(vertex, defines, library)
        fs = load_source(fragment, defines, library)
    except OSError as error:
        raise ShaderError(f"cannot read shader: {error}") from None
    try:
        return ctx.program(vertex_shader=vs.text, fragment_shader=fs.text)
    except moderngl.Error as error:
        # moderngl's message: "GLSL Compiler failed\n\n<stage>\n====\n<driver log>".
        head, _, log = str(error).partition("=\n")
        stage = fs if "fragment_shader" in head else vs
        if "Linker" in head:
            raise ShaderError(f"{vertex} + {fragment}: link failed: {log.strip()}") from None
        raise stage.explain(log) from None
