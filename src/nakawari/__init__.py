"""nakawari: stroke correspondence and inbetweening for raster line art."""

__version__ = "0.1.0"
