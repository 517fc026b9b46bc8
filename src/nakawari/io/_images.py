"""Reading and writing raster images.

Every image that enters nakawari passes :func:`read_image`, which turns the many PNG/JPEG
flavours found in production (8- or 16-bit, grey, palette, RGB, RGBA) into one form:
an ``(H, W, 3)`` uint8 RGB array composited over white. Lines drawn in the alpha channel
of a transparent PNG therefore come out as dark pixels on white.
"""

from __future__ import annotations

import io as _stdio
import os
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from ._atomic import write_bytes_atomic

__all__ = ["MAX_PIXELS", "InputError", "encode_png", "read_image", "write_png"]

#: Largest image accepted, in pixels (width x height). 8K UHD is 33.2 Mpx; above this
#: the label maps and distance transforms of two frames no longer fit comfortably in
#: memory on a 24 GB machine, so the input is refused with a clear message.
MAX_PIXELS = 40_000_000


class InputError(ValueError):
    """A user-supplied input is unusable. ``str(err)`` is one line naming the file."""


def read_image(path: str | os.PathLike[str]) -> np.ndarray:
    """Read an image file as ``(H, W, 3)`` uint8 RGB composited over white.

    Parameters
    ----------
    path : path-like
        PNG, JPEG, BMP, TIFF or any other format Pillow reads.

    Returns
    -------
    numpy.ndarray
        ``(H, W, 3)`` uint8, RGB order.

    Raises
    ------
    InputError
        If the file is missing, not an image, empty or larger than :data:`MAX_PIXELS`.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    Image.MAX_IMAGE_PIXELS = None  # we apply our own, clearer limit below
    try:
        with Image.open(p) as im:
            w, h = im.size
            if w == 0 or h == 0:
                raise InputError(f"{p}: image has 0 pixels ({w}x{h})")
            if w * h > MAX_PIXELS:
                raise InputError(
                    f"{p}: image is {w}x{h} = {w * h} pixels, above the limit of {MAX_PIXELS}"
                )
            im.load()
            return _to_rgb(im)
    except InputError:
        raise
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as err:
        raise InputError(f"{p}: not a readable image ({err.__class__.__name__}: {err})") from None


def _to_rgb(im: Image.Image) -> np.ndarray:
    if im.mode == "P":
        im = im.convert("RGBA")
    if im.mode in ("I;16", "I;16B", "I;16L", "I"):
        a = np.asarray(im, dtype=np.float64)
        peak = 65535.0 if a.max() > 255 else 255.0
        g = np.clip(np.round(a * (255.0 / peak)), 0, 255).astype(np.uint8)
        return np.repeat(g[:, :, None], 3, axis=2)
    if im.mode in ("LA", "RGBA", "PA") or "transparency" in im.info:
        rgba = np.asarray(im.convert("RGBA"), dtype=np.float32)
        alpha = rgba[:, :, 3:4] / 255.0
        rgb = rgba[:, :, :3] * alpha + 255.0 * (1.0 - alpha)
        return np.clip(np.round(rgb), 0, 255).astype(np.uint8)
    return np.ascontiguousarray(np.asarray(im.convert("RGB"), dtype=np.uint8))


def encode_png(array: np.ndarray) -> bytes:
    """Encode a uint8 (grey or RGB) or uint16 (grey) array as PNG bytes, deterministically."""
    a = np.ascontiguousarray(array)
    if a.dtype == np.uint16 and a.ndim == 2:
        im = Image.fromarray(a.astype("<u2"))
    elif a.dtype == np.uint8 and a.ndim in (2, 3):
        im = Image.fromarray(a)
    else:
        raise ValueError(
            f"array: expected uint8 (H, W[, 3|4]) or uint16 (H, W), got {a.dtype} {a.shape}"
        )
    buf = _stdio.BytesIO()
    im.save(buf, format="PNG", optimize=False, compress_level=6)
    return buf.getvalue()


def write_png(path: str | os.PathLike[str], array: np.ndarray) -> None:
    """Write ``array`` as a PNG at ``path`` atomically (see :func:`encode_png`)."""
    write_bytes_atomic(path, encode_png(array))
