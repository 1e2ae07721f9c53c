"""A stand-in for astro_core for tests of the experiment plumbing (protocol, report, CLI).

``fake_core`` flies the pure-Python reference controller against a toy plant: first-order
rotational dynamics driven by Table 2.1.1's torque pairs, gauges from the SPEC §2 geometry,
no noise unless asked.  It is *not* a simulator of ASTRO; it only has the same calls as
astro_core.Plant so the experiment code can be exercised without the native extension.
"""

from __future__ import annotations

import math
import types

import numpy as np
import pytest

import astro.reference as reference
from astro.experiments import backend

L_FT = 31.5 / 12.0
GAUGES = np.array([[L_FT / 2, -L_FT / 2, 0], [L_FT / 2, L_FT / 2, 0],
                   [-L_FT / 2, 0, L_FT / 2], [-L_FT / 2, 0, -L_FT / 2]])


def rot(roll, pitch, yaw):
    g, b, a = map(math.radians, (roll, pitch, yaw))
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rx = np.array([[1, 0, 0], [0, math.cos(g), -math.sin(g)], [0, math.sin(g), math.cos(g)]])
    return rz @ ry @ rx


class FakePlant:
    PARAMS = {"gauge_counts_per_ft": 14.0, "pool_depth_ft": 12.0, "gauge_noise": 0.0}

    def __init__(self, seed=0, params=None):
        self.p = dict(self.PARAMS)
        for k, v in (params or {}).items():
            if k not in self.p:
                raise ValueError(f"unknown plant parameter {k!r}")
            self.p[k] = v
        self.rng = np.random.default_rng(seed)
        self.att = np.zeros(3)  # roll, pitch, yaw deg
        self.w = np.zeros(3)  # deg/s
        self.depth = 6.0
        self.vz = 0.0
        self.t = 0.0
        self.holds, self.pushes = [], []

    def params(self):
        return dict(self.p)

    def set_pose(self, roll=0.0, pitch=0.0, yaw=0.0, depth=None, x=0.0, y=0.0):
        self.att = np.array([roll, pitch, yaw], float)
        self.depth = 6.0 if depth is None else depth

    def hold(self, t_start, duration, roll=0.0, pitch=0.0, yaw=None, position=None):
        self.holds.append((t_start, duration, roll, pitch))

    def push(self, t_start, duration, force=None, torque=None, frame="body"):
        self.pushes.append((t_start, duration, np.array(force or [0, 0, 0.0]),
                            np.array(torque or [0, 0, 0.0])))

    def _reading(self):
        r = rot(*self.att)
        up = r[2]
        depths = self.depth - GAUGES @ up
        noise = self.rng.normal(0, self.p["gauge_noise"], 4)
        g = np.clip(np.round(2048 + self.p["gauge_counts_per_ft"] * depths + noise), 0, 4095)
        rates = np.clip(np.round(2048 + 22.876 * self.w * np.array([-1, 1, -1])), 0, 4095)
        return types.SimpleNamespace(gauges=tuple(int(x) for x in g),
                                     gyros=tuple(int(x) for x in rates))

    def sample(self):
        return self._reading()

    def advance(self, motors, dt):
        self.step(motors, dt)

    def step(self, motors, dt):
        m = np.asarray(motors, float)
        tq = np.array([m[4] + m[7] - m[5] - m[6], m[1] + m[3] - m[0] - m[2],
                       m[0] + m[1] - m[2] - m[3]]) * 0.8  # deg/s² per level (toy)
        heave = (m[6] + m[7]) * 0.01  # ft/s² per level, up
        h = 0.01
        for _ in range(max(1, int(round(dt / h)))):
            acc = tq - 1.2 * self.w
            for t0, dur, *f in self.pushes:
                if t0 <= self.t < t0 + dur:
                    acc = acc + f[1] * 2.0
            for t0, dur, roll, pitch in self.holds:
                if t0 <= self.t < t0 + dur:
                    acc = 20.0 * (np.array([roll, pitch, self.att[2]]) - self.att) - 10 * self.w
            self.w = self.w + acc * h
            self.att = self.att + self.w * h
            self.vz += (-heave - 0.5 * self.vz) * h
            self.depth += self.vz * h
            self.t += h
        return self._reading()

    def truth(self):
        return types.SimpleNamespace(roll=self.att[0], pitch=self.att[1], yaw=self.att[2],
                                     depth=self.depth, omega=tuple(self.w))


@pytest.fixture
def fake_core(monkeypatch):
    core = types.SimpleNamespace(Plant=FakePlant, Controller=reference.Controller)
    monkeypatch.setattr(backend, "_core", lambda: core)
    return core
