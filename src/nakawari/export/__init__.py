"""Stage 6: outputs for people and for other tools (pictures, SVG, GIF, MP4)."""

from ._animation import encode_gif, encode_mp4, even_size
from ._bundle import InbetweenOptions, inbetween_outputs, match_outputs
from ._figures import areas_figure, pair_colours, strokes_figure
from ._svg import COORDINATES_NOTE, animated_svg, frame_svg

__all__ = sorted(
    [
        "COORDINATES_NOTE",
        "InbetweenOptions",
        "animated_svg",
        "areas_figure",
        "encode_gif",
        "encode_mp4",
        "even_size",
        "frame_svg",
        "inbetween_outputs",
        "match_outputs",
        "pair_colours",
        "strokes_figure",
    ]
)
