"""The [station] section of the shared TOML configuration (see docs/config.md, docs/station.md)."""

from __future__ import annotations

from astro.config import Key, Section, register

AXES = ("thc_x", "thc_y", "thc_z", "rhc_roll", "rhc_pitch", "rhc_yaw")

SECTION = register(Section("station", "Operator station (SECS, astro-run).", [
    Key("wlen", int, 5, "re-request status/gauges/gyros not heard within this many received "
        "messages (WLEN, PVSECS.H)", unit="messages", range=(1, 255)),
    Key("poll", str, "always", "when to poll gauges and gyros: 'always' (roll, pitch, depth and "
        "charts stay live) or 'display' (only while the `s` display is on, as in 1990)",
        choices=("always", "display")),
    Key("resend_after", float, 0.5, "with nothing received for this long, re-send the polls "
        "(WLEN counts messages, so a silent link would otherwise never be re-asked)",
        unit="s", range=(0.01, 60.0)),
    Key("min_answer_interval", float, 0.05, "a vehicle request for an unchanged value answered "
        "less than this long ago is not answered again (keeps duplicate request chains from "
        "filling the line); 0 answers every request, as in 1990", unit="s", range=(0.0, 5.0)),
    Key("link_lost_after", float, 2.0, "no message for this long raises the link-loss alarm",
        unit="s", range=(0.1, 600.0)),
    Key("data_dir", str, ".", "folder for the automatically named data files (no name given with `a`; a "
        "name given with `a` is relative to the current folder)"),
    Key("file_pattern", str, "astro_%Y%m%d_%H%M%S.dat", "data file name (strftime pattern) used "
        "when no name was given with `a`; checked at start-up: it must expand to a file name "
        "(not hidden) in a folder that exists and takes new files, short enough for the "
        "longest name its dump may write, with no control characters (not %n, %t) and no "
        "unknown % code (docs/station.md)"),
    Key("telemetry_interval", float, 1.0, "headless mode prints a telemetry line this often, "
        "on a fixed grid of station time (scaled by --time-scale)", unit="s", range=(0.01, 3600.0)),
    Key("refresh", float, 0.2, "console refresh period", unit="s", range=(0.02, 10.0)),
    Key("chart_span", float, 60.0, "strip charts show this much history", unit="s",
        range=(5.0, 3600.0)),
    Key("jog_step", int, 16, "a jog key moves a hand-controller axis this much (centre 128)",
        unit="counts", range=(1, 127)),
    Key("counts_per_foot", float, 14.0, "gauge counts per foot of depth, for the displayed "
        "depth (≈ 14: §5.3, depth gain 40 saturates at ~2 ft; the plant uses 14)", unit="counts/ft",
        range=(1.0, 10000.0)),
    Key("depth_zero_counts", float, 2048.0, "mean gauge count at 0 ft (surface), for the "
        "displayed depth (the simulator's gauges read ≈ 2048 at the surface)", unit="counts", range=(-4096.0, 4096.0)),
    Key("bell", bool, True, "ring the terminal bell on leak and link-loss alarms (`o` mutes)"),
    Key("gamepad", bool, False, "read the hand controllers from a gamepad (needs the 'gamepad' "
        "extra: python3 -m pip install '.[gamepad]' in the clone)"),
    Key("gamepad_index", int, 0, "which joystick pygame opens", range=(0, 15)),
    Key("gamepad_axes", int, [0, 1, 4, 3, 2, 5], "pygame axis number for THC x, y, z and RHC "
        "roll, pitch, yaw; -1 = not mapped (stays centred)", range=(-1, 31), length=6),
    Key("gamepad_invert", bool, [False, True, True, False, True, False], "flip the sign of each "
        "mapped axis (same order as gamepad_axes)", length=6),
    Key("gamepad_deadzone", float, 0.08, "axis values smaller than this read as centred",
        unit="fraction of full travel", range=(0.0, 0.9)),
]))  # fmt: skip

