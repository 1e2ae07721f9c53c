"""ASTRO: the Python side of the project (reference math, PIVECS, vehicle, station, experiments)."""

__version__ = "0.1.0"
