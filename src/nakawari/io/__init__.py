"""File input and output: the only part of nakawari that touches the disk."""

from ._atomic import write_bytes_atomic, write_text_atomic
from ._images import MAX_PIXELS, InputError, encode_png, read_image, write_png
from ._project import (
    CORRESPONDENCE,
    correspondence_document,
    file_sha256,
    read_corrections,
    write_match_outputs,
)

__all__ = sorted(
    [
        "CORRESPONDENCE",
        "MAX_PIXELS",
        "correspondence_document",
        "file_sha256",
        "read_corrections",
        "write_match_outputs",
        "InputError",
        "encode_png",
        "read_image",
        "write_bytes_atomic",
        "write_png",
        "write_text_atomic",
    ]
)
