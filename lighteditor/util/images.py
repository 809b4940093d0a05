"""PNG in and out (Pillow), for every front end: encode, write atomically, decode within a size limit.

No GL, no UI: the command line, the editor, the bench and the texture loader all use these.
"""

from __future__ import annotations

import io
import struct
import warnings
import zlib
from pathlib import Path

import numpy as np

from lighteditor.util.atomic import write_atomically
from lighteditor.util.errors import RenderError

# A texture is at most 8192 texels a side. Every OpenGL 3.3 driver takes 8192 (GL_MAX_TEXTURE_SIZE is 16384 on
# llvmpipe and most GPUs), 8192 x 8192 RGB is 192 MiB of texels, and a ground drawn without mipmaps at 1920 x 1200
# shows no more detail from a larger one (it only aliases more). Checked from the PNG header, before any
# pixel is decoded, so a small file that would decode to gigabytes (a decompression bomb) is refused at once.
MAX_SIDE = 8192
MAX_PIXELS = MAX_SIDE * MAX_SIDE
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class ImageError(RenderError):
    """An image file that cannot be used: missing, unreadable, not a PNG, damaged or too large."""


def encode_png(pixels: np.ndarray, **settings: int) -> bytes:
    """uint8 H x W x 3 (or 4, or H x W) as PNG bytes; `settings` are Pillow's PNG options (compress_type...)."""
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels)).save(buffer, format="PNG", **settings)
    return buffer.getvalue()


def write_png(path: str | Path, pixels: np.ndarray) -> None:
    """Encode and write atomically: the previous file survives any failure. Raises OSError."""
    write_atomically(path, encode_png(pixels))


def png_size(path: str | Path) -> tuple[int, int]:
    """(width, height) from the PNG header alone; ImageError if the file is not a PNG or cannot be read."""
    path = Path(path)
    try:
        with path.open("rb") as file:
            head = file.read(33)
    except IsADirectoryError:
        raise ImageError(f"{str(path)!r} is a folder, not a PNG file") from None
    except OSError as error:
        raise ImageError(f"cannot read {str(path)!r}: {error.strerror or error}") from None
    if not head.startswith(PNG_SIGNATURE):
        what = "is empty" if not head else "is not a PNG file (no PNG signature)"
        raise ImageError(f"{str(path)!r} {what}")
    if len(head) < 33 or head[12:16] != b"IHDR":
        raise ImageError(f"{str(path)!r} is a damaged PNG file (no image header)")
    width, height = struct.unpack(">II", head[16:24])
    return width, height


def read_png(path: str | Path, max_side: int = MAX_SIDE) -> np.ndarray:
    """A PNG file as uint8 H x W x 3 (row 0 is the file's top row), any PNG colour type and bit depth.

    Grey, palette and alpha images become RGB (alpha is dropped: the tutorial's shader multiplies the
    light by the texture's rgb); 16-bit samples are scaled to 8 bits. Raises ImageError in one line."""
    from PIL import Image

    path = Path(path)
    width, height = png_size(path)
    if width == 0 or height == 0:
        raise ImageError(f"{str(path)!r} is a damaged PNG file (it says {width} x {height} pixels)")
    if width > max_side or height > max_side:
        raise ImageError(f"{str(path)!r} is {width} x {height} pixels; textures are limited to "
                         f"{max_side} x {max_side}")
    Image.MAX_IMAGE_PIXELS = max(MAX_PIXELS, max_side * max_side)  # Pillow's own bomb check agrees with ours
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a warning from the decoder means the file is not what it says
            with Image.open(path, formats=["PNG"]) as image:
                image.load()
                return _to_rgb(image)
    except (OSError, SyntaxError, ValueError, EOFError, struct.error, zlib.error, Warning,
            Image.DecompressionBombError) as error:
        raise ImageError(f"cannot decode {str(path)!r}: {_reason(error)}") from None


def _to_rgb(image: object) -> np.ndarray:
    from PIL import Image

    assert isinstance(image, Image.Image)
    if image.mode in ("I;16", "I;16B", "I;16L", "I"):  # 16-bit grey: Pillow's RGB conversion would clip it
        grey = np.asarray(image, dtype=np.float64)
        grey = np.clip(np.rint(grey / 257.0), 0, 255).astype(np.uint8)
        return np.repeat(grey[..., None], 3, axis=2)
    if image.mode == "P" and "transparency" in image.info:
        image = image.convert("RGBA")  # what Pillow asks for palette transparency; the alpha is then dropped
    return np.asarray(image.convert("RGB"), dtype=np.uint8).copy()


def _reason(error: BaseException) -> str:
    text = " ".join(str(error).split()) or type(error).__name__
    return text[0].lower() + text[1:]
