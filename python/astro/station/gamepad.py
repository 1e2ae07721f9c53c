"""Hand controllers from a gamepad (pygame, the optional extra `gamepad`).

The 1990 hand controllers were potentiometers read as 0–255 with 0x80 centre (SECSFUNS.C
ReadTHC / ReadRHC, which also flipped THC y to keep the frame right-handed). Here each of
the six channels — THC x, y, z and RHC roll, pitch, yaw — comes from a configurable pygame
axis ([station] gamepad_axes, -1 = unmapped), with an optional sign flip (gamepad_invert)
and a dead zone (gamepad_deadzone, fraction of travel). Without pygame, `open_gamepad`
raises GamepadError with the install command; the keyboard jog keys keep working.
"""

from __future__ import annotations

from collections.abc import Sequence

from .state import HC_CENTRE


class GamepadError(RuntimeError):
    """No usable gamepad: the message says why and what to do."""


def axis_to_byte(value: float, invert: bool = False, deadzone: float = 0.0) -> int:
    """A pygame axis reading (−1…1) → hand-controller byte 0–255, 0x80 at rest."""
    v = max(-1.0, min(1.0, float(value)))
    if invert:
        v = -v
    if abs(v) < deadzone:
        return HC_CENTRE
    return max(0, min(255, HC_CENTRE + round(v * 127)))


def map_axes(readings: Sequence[float], axes: Sequence[int], invert: Sequence[bool],
             deadzone: float) -> tuple[list[int], list[int]]:
    """Axis readings (index = pygame axis) → (thc[3], rhc[3]) bytes through the mapping."""
    out = []
    for axis, inv in zip(axes, invert):
        if axis < 0 or axis >= len(readings):
            out.append(HC_CENTRE)
        else:
            out.append(axis_to_byte(readings[axis], inv, deadzone))
    return out[:3], out[3:6]


class Gamepad:
    """An opened pygame joystick; `read()` returns (thc, rhc) as byte lists."""

    def __init__(self, pygame, joystick, axes, invert, deadzone) -> None:
        self._pygame = pygame
        self._js = joystick
        self.axes, self.invert, self.deadzone = tuple(axes), tuple(invert), deadzone
        self.name = joystick.get_name()

    def read(self) -> tuple[list[int], list[int]]:
        self._pygame.event.pump()
        readings = [self._js.get_axis(i) for i in range(self._js.get_numaxes())]
        return map_axes(readings, self.axes, self.invert, self.deadzone)


def open_gamepad(station_cfg) -> Gamepad:
    """Open joystick `gamepad_index` with the [station] mapping; GamepadError if impossible."""
    try:
        import os

        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame
    except ImportError:
        raise GamepadError("gamepad = true needs pygame: python3 -m pip install '.[gamepad]' in the clone "
                           "(or set [station] gamepad = false and use the jog keys)") from None
    pygame.display.init()  # joystick events need the display subsystem on some platforms
    pygame.joystick.init()
    n = pygame.joystick.get_count()
    idx = station_cfg.gamepad_index
    if idx >= n:
        raise GamepadError(f"no gamepad number {idx}: pygame sees {n} joystick(s)")
    js = pygame.joystick.Joystick(idx)
    js.init()
    return Gamepad(pygame, js, station_cfg.gamepad_axes, station_cfg.gamepad_invert,
                   station_cfg.gamepad_deadzone)
