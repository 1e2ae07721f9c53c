"""``python -m astro.vehicle`` = ``astro-vehicle``."""

from .cli import main

main()
