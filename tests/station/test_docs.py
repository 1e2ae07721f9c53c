"""The station's docs show what the code does (copies that would otherwise drift)."""

from pathlib import Path

import astro.station.config as station_config

ROOT = Path(__file__).resolve().parents[2]


def test_config_md_shows_the_real_station_schema():
    # GIVEN the [station] example in docs/config.md, labelled with the file it copies
    doc = (ROOT / "docs" / "config.md").read_text(encoding="utf-8")
    label = "```python\n# python/astro/station/config.py\n"
    start = doc.index(label) + len(label)
    shown = doc[start:doc.index("```\n", start)]
    # WHEN compared with that file THEN it is the file, exactly
    assert shown == Path(station_config.__file__).read_text(encoding="utf-8")
