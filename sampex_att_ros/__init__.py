"""sampex_att_ros: replay SAMPEX telemetry and reproduce its attitude systems."""

__all__ = ["__version__"]

__version__ = "0.1.0"
