"""File input and output: the only part of nakawari that touches the disk."""

from ._atomic import write_bytes_atomic, write_text_atomic
from ._images import MAX_PIXELS, InputError, encode_png, read_image, write_png
from ._inbetween import INBETWEEN_MANIFEST, write_inbetween_outputs
from ._project import (
    CORRESPONDENCE,
    correspondence_document,
    file_sha256,
    read_corrections,
    write_match_outputs,
)
from ._synth import TRUTH_FORMAT, read_case, write_case
from ._ui import (
    UI_STATE,
    parse_corrections,
    read_project_document,
    read_ui_state,
    save_ui_project,
    write_ui_state,
)

__all__ = sorted(
    [
        "CORRESPONDENCE",
        "INBETWEEN_MANIFEST",
        "InputError",
        "MAX_PIXELS",
        "TRUTH_FORMAT",
        "UI_STATE",
        "correspondence_document",
        "encode_png",
        "file_sha256",
        "parse_corrections",
        "read_case",
        "read_corrections",
        "read_image",
        "read_project_document",
        "read_ui_state",
        "save_ui_project",
        "write_bytes_atomic",
        "write_case",
        "write_inbetween_outputs",
        "write_match_outputs",
        "write_png",
        "write_text_atomic",
        "write_ui_state",
    ]
)
