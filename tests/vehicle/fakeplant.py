"""A tiny stand-in for astro_core.Plant: roll and heave only, exact SPEC §2 gauge geometry.

Just enough physics for the flight software's wiring tests: thrusters LY/UY/SZ/PZ roll it,
SZ/PZ heave it, with linear damping; no noise unless asked. Counts: 2048 + C·depth.
"""

import math
from types import SimpleNamespace

C = 14.0  # counts per foot (depth gain 40 → full thrust at ≈ 2 ft, thesis §5.3)
L = 31.5 / 12.0  # ft, gauge spacing (SPEC §2)
GAUGES = ((L / 2, -L / 2, 0.0), (L / 2, L / 2, 0.0), (-L / 2, 0.0, L / 2), (-L / 2, 0.0, -L / 2))
GYRO_COUNTS_PER_DEG_S = 22.9


class FakePlant:
    def __init__(self, depth=10.0, roll=0.0, roll_gain=6.0, roll_damp=1.5, heave_gain=0.05,
                 heave_damp=1.0, leaks=0):
        self.t = 0.0
        self.roll = roll  # deg
        self.rate = 0.0  # deg/s
        self.depth = depth  # ft, positive down
        self.vz = 0.0  # ft/s up
        self.roll_gain, self.roll_damp = roll_gain, roll_damp
        self.heave_gain, self.heave_damp = heave_gain, heave_damp
        self.leaks = leaks
        self.steps = []  # (motors, dt)
        self.gyro_override = None
        self.gauge_override = None

    def step(self, motors, dt):
        m = list(motors)
        self.steps.append((tuple(m), dt))
        u_roll = (m[4] - m[5] - m[6] + m[7]) / 4.0
        u_z = (m[6] + m[7]) / 2.0
        self.rate += (self.roll_gain * u_roll - self.roll_damp * self.rate) * dt
        self.roll += self.rate * dt
        self.vz += (self.heave_gain * u_z - self.heave_damp * self.vz) * dt
        self.depth -= self.vz * dt
        self.t += dt
        return self.sensors()

    def sensors(self):
        g = math.radians(self.roll)
        gauges = []
        for x, y, z in GAUGES:
            zp = math.sin(g) * y + math.cos(g) * z  # pitch 0: third row of R, SPEC §3.5 Eq. (23)
            gauges.append(int(round(2048 + C * (self.depth - zp))))
        raw_roll = int(round(2047 - GYRO_COUNTS_PER_DEG_S * self.rate))
        gyros = [min(max(raw_roll, 0), 4095), 2048, 2047]
        if self.gauge_override is not None:
            gauges = list(self.gauge_override)
        if self.gyro_override is not None:
            gyros = list(self.gyro_override)
        return SimpleNamespace(gauges=gauges, gyros=gyros, leaks=self.leaks)

    def truth(self):
        return SimpleNamespace(roll=self.roll, pitch=0.0, yaw=0.0, depth=self.depth)
