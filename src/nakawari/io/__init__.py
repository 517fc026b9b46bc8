"""File input and output: the only part of nakawari that touches the disk."""

from ._atomic import write_bytes_atomic, write_text_atomic
from ._images import MAX_PIXELS, InputError, encode_png, read_image, write_png

__all__ = sorted(
    [
        "MAX_PIXELS",
        "InputError",
        "encode_png",
        "read_image",
        "write_bytes_atomic",
        "write_png",
        "write_text_atomic",
    ]
)
