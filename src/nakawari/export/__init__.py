"""Stage 6: outputs for people and for other tools."""

from ._figures import areas_figure, pair_colours, strokes_figure

__all__ = sorted(["areas_figure", "pair_colours", "strokes_figure"])
