"""Astronomy and geophysics of date: frames, time scales, orbit, sun, eclipse, field models."""
