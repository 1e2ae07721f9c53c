"""Figures drawn like the thesis's chapter 5 plots (matplotlib, Agg backend).

One PNG per run: (a) roll angle γ and (b) pitch angle β against time with the desired
angle and its ±5° band marked, and (c) depth against time with the ±0.5 ft band about the
hold depth (§5.2, §5.3); for the power-off runs also the raw gauges and the gyro rates
(§5.4); for the PD step runs also the error angle φe (Fig. 5.1.2).  Units: seconds,
degrees, feet, counts.  Files are written atomically, with the mode a plain open() gives
a new file (0666 less the umask, astro.atomic.NEW_FILE_MODE), as the station's data files.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from astro.atomic import NEW_FILE_MODE, taken, write_atomic  # noqa: E402

ANGLE_BAND_DEG = 5.0  # §5.2 / §6: "maintained within ±5 degrees"
DEPTH_BAND_FT = 0.5  # §5.3: "within ±0.5 feet of the desired depth"


def _band(ax, centre, half, label):
    ax.axhline(centre, color="0.3", lw=0.8, ls="--", label=label)
    ax.axhspan(centre - half, centre + half, color="tab:green", alpha=0.12,
               label=f"±{half:g}")


def attitude_figure(t, roll, pitch, desired, title, depth_ft=None, hold_ft=None,
                    depth_label="hold depth"):
    """A Figure with roll γ, pitch β (deg) and optionally depth (ft) against time (s).

    ``desired`` is (roll, pitch) in degrees, either constant or arrays the length of ``t``;
    sample k's holds until sample k + 1, so the line and the band step where it changes."""
    rows = 3 if depth_ft is not None else 2
    fig, axes = plt.subplots(rows, 1, figsize=(7.0, 2.4 * rows), sharex=True)
    t = np.asarray(t, dtype=float)
    for ax, y, d, name in ((axes[0], roll, desired[0], "(a) Roll Angle Gamma"),
                           (axes[1], pitch, desired[1], "(b) Pitch Angle Beta")):
        d = np.broadcast_to(np.asarray(d, dtype=float), t.shape)
        ax.plot(t, y, color="k", lw=0.9)
        ax.plot(t, d, color="0.3", lw=0.8, ls="--", label="desired", drawstyle="steps-post")
        ax.fill_between(t, d - ANGLE_BAND_DEG, d + ANGLE_BAND_DEG, color="tab:green",
                        alpha=0.12, label=f"±{ANGLE_BAND_DEG:g}°", step="post")
        ax.set_ylabel("degrees")
        ax.set_title(name, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    if depth_ft is not None:
        ax = axes[2]
        ax.plot(t, depth_ft, color="k", lw=0.9)
        if hold_ft is not None:
            _band(ax, hold_ft, DEPTH_BAND_FT, depth_label)
        ax.invert_yaxis()  # depth grows downwards, as in Fig. 5.3.1
        ax.set_ylabel("depth (ft)")
        ax.set_title("(c) Average Depth", fontsize=9, loc="left")
        ax.grid(alpha=0.3)
        if hold_ft is not None:
            ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def sensor_figure(t, gauges, rates_dps, title):
    """A Figure of the raw sensors at rest (§5.4): (a) the four pressure gauges' 12-bit counts
    (Fig. 5.4.1) and (b) the roll, pitch and yaw rates in °/s (Figs. 5.4.3–5.4.5)."""
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 4.8), sharex=True)
    t = np.asarray(t, dtype=float)
    g = np.asarray(gauges, dtype=float)
    for k in range(g.shape[1]):
        axes[0].plot(t, g[:, k], lw=0.8, label=f"gauge {k + 1}")
    axes[0].set_ylabel("counts")
    axes[0].set_title("(a) Pressure Gauge Readings", fontsize=9, loc="left")
    r = np.asarray(rates_dps, dtype=float)
    for k, name in enumerate(("roll", "pitch", "yaw")):
        axes[1].plot(t, r[:, k], lw=0.8, label=f"{name} rate")
    axes[1].set_ylabel("degrees/s")
    axes[1].set_title("(b) Rate Gyro Readings", fontsize=9, loc="left")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right", ncol=4)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def error_angle_figure(t, theta_e_deg, title, panel="Error Angle φe"):
    """A Figure of the equivalent angle-axis error φe (deg, ≥ 0) against time (s), as
    Fig. 5.1.2 plots it: the offset the PD controller leaves shows as a floor above zero."""
    fig, ax = plt.subplots(1, 1, figsize=(7.0, 2.6))
    ax.plot(np.asarray(t, dtype=float), np.asarray(theta_e_deg, dtype=float), color="k", lw=0.9)
    ax.axhline(ANGLE_BAND_DEG, color="tab:green", lw=0.8, ls="--", label=f"{ANGLE_BAND_DEG:g}°")
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel("degrees")
    ax.set_xlabel("time (s)")
    ax.set_title(panel, fontsize=9, loc="left")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


# Image formats a figure may be written in, by file suffix (matplotlib's own writers).
FORMATS = {".png": "png", ".jpg": "jpg", ".jpeg": "jpg", ".pdf": "pdf", ".svg": "svg"}


def figure_format(path) -> str:
    """The image format ``path``'s suffix names (``.png``, ``.jpg``/``.jpeg``, ``.pdf``,
    ``.svg``, any case); ValueError with one line for any other suffix or none."""
    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        what = (f"{path.suffix!r} is not an image format this tool writes" if path.suffix
                else "no suffix to name the image format")
        raise ValueError(f"{path}: {what} (use {', '.join(FORMATS)})")
    return fmt


def save_figure(fig, path, force: bool = False) -> Path:
    """Write ``fig`` to ``path`` atomically, in the format its suffix names (figure_format:
    PNG, JPEG, PDF or SVG); FileExistsError unless ``force``, IsADirectoryError for a
    directory, ValueError for a suffix naming no format."""
    path = Path(path)
    try:
        fmt = figure_format(path)
        if path.is_dir():
            raise IsADirectoryError(f"{path} is a directory, not an image file")
        if taken(str(path)) and not force:  # a dangling symlink counts, as for data files
            raise FileExistsError(f"{path} exists (use --force to replace it)")
    except BaseException:
        plt.close(fig)
        raise
    # Replaces (--force) as it always did; open()'s mode, not mkstemp's 0600; no folder fsync.
    try:
        write_atomic(path, lambda fh: fig.savefig(fh, format=fmt, dpi=110), binary=True,
                     replace=True, mode=NEW_FILE_MODE, sync_folder=False)
    finally:
        plt.close(fig)
    return path


save_png = save_figure  # the report's figures are all .png; kept for its callers


def write_text_atomic(path, text: str, force: bool = False) -> Path:
    """Write ``text`` (UTF-8) atomically, with open()'s mode; FileExistsError unless ``force``."""
    path = Path(path)
    if taken(str(path)) and not force:
        raise FileExistsError(f"{path} exists (use --force to replace it)")
    write_atomic(path, lambda fh: fh.write(text), encoding="utf-8", replace=True,
                 mode=NEW_FILE_MODE, sync_folder=False)
    return path
