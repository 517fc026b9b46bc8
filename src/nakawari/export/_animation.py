"""Raster sequences: animated GIF and MP4 (H.264) of keys and inbetweens.

Encoding is in memory for the GIF (Pillow through imageio). For the MP4, imageio-ffmpeg's
bundled ffmpeg writes into a private temporary folder that is read back and removed, so
callers still get bytes and write them atomically with :mod:`nakawari.io`.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence

import numpy as np

__all__ = ["encode_gif", "encode_mp4", "even_size", "mp4_writer"]


def _stack(frames: Sequence[np.ndarray]) -> np.ndarray:
    if len(frames) == 0:
        raise ValueError("frames: expected at least one frame, got none")
    shapes = {f.shape for f in frames}
    if len(shapes) != 1:
        raise ValueError(f"frames: expected frames of one size, got {sorted(shapes)}")
    (shape,) = shapes
    if len(shape) != 3 or shape[2] != 3 or frames[0].dtype != np.uint8:
        raise ValueError(f"frames: expected (H, W, 3) uint8 RGB, got {shape} {frames[0].dtype}")
    return np.stack(frames)


def encode_gif(frames: Sequence[np.ndarray], *, durations_ms: Sequence[float], loop: bool = True) -> bytes:
    """An animated GIF, one GIF frame per drawing, each shown for its duration.

    Parameters
    ----------
    frames : sequence of (H, W, 3) uint8
        The drawings in order.
    durations_ms : sequence of float
        How long each is shown, in ms (GIF rounds to 10 ms). A drawing on twos simply has
        twice the duration.
    loop : bool
        Loop forever (else play once).

    Examples
    --------
    >>> import imageio.v3 as iio
    >>> data = encode_gif([np.zeros((4, 6, 3), np.uint8), np.full((4, 6, 3), 255, np.uint8)], durations_ms=[80, 80])
    >>> iio.imread(data, extension=".gif", index=None).shape
    (2, 4, 6, 3)
    """
    import imageio.v3 as iio

    stack = _stack(frames)
    if len(durations_ms) != len(stack):
        raise ValueError(f"durations_ms: expected {len(stack)} durations, got {len(durations_ms)}")
    durations = [max(20, int(round(float(d) / 10.0)) * 10) for d in durations_ms]
    return iio.imwrite("<bytes>", stack, extension=".gif", duration=durations, loop=0 if loop else 1)


def even_size(frame: np.ndarray) -> np.ndarray:
    """Pad a frame with white on the right and bottom to even width and height (H.264 needs it)."""
    h, w = frame.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return frame
    out = np.full((h + h % 2, w + w % 2, 3), 255, np.uint8)
    out[:h, :w] = frame
    return out


def mp4_writer(path: str, *, width: int, height: int, fps: float):
    """A primed imageio-ffmpeg generator writing H.264 (yuv420p, bit-exact, one thread) to
    ``path``; ``send`` it (height, width, 3) uint8 frames of even size, then ``close`` it.
    The one place that sets the encoder, for :func:`encode_mp4` and streamed sequences."""
    import imageio_ffmpeg

    writer = imageio_ffmpeg.write_frames(
        path,
        (width, height),
        fps=float(fps),
        codec="libx264",
        pix_fmt_out="yuv420p",
        macro_block_size=1,
        ffmpeg_log_level="error",
        output_params=["-crf", "18", "-preset", "medium", "-threads", "1", "-fflags", "+bitexact",
                       "-flags:v", "+bitexact", "-movflags", "+faststart"],
    )  # fmt: skip
    writer.send(None)
    return writer


def encode_mp4(frames: Sequence[np.ndarray], *, fps: float = 24.0) -> bytes:
    """An H.264 MP4 (yuv420p, plays in browsers), one video frame per item of ``frames``.

    Frames with an odd width or height are padded with white to even size (see
    :func:`even_size`). Hold a drawing on twos by repeating it.
    """
    stack = _stack(frames)
    if not 1.0 <= float(fps) <= 120.0:
        raise ValueError(f"fps: expected 1..120 frames per second, got {fps!r}")
    padded = [even_size(f) for f in stack]
    h, w = padded[0].shape[:2]
    with tempfile.TemporaryDirectory(prefix="nakawari-mp4-") as tmp:
        path = os.path.join(tmp, "out.mp4")
        writer = mp4_writer(path, width=w, height=h, fps=fps)
        for f in padded:
            writer.send(np.ascontiguousarray(f))
        writer.close()
        with open(path, "rb") as handle:
            return handle.read()
