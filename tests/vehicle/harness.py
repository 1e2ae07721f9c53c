"""A vehicle on a memory link driven step by step with a fake wall clock (no threads)."""

from astro.config import defaults
from astro.pivecs import memory_link_pair
from astro.vehicle import EventLog, ScaledClock, SimBackend, Vehicle

from .fakeplant import FakePlant


class FakeWall:
    def __init__(self):
        self.t = 1000.0

    def __call__(self):
        return self.t

    def sleep(self, dt):
        self.t += max(dt, 0.0)


class Harness:
    """``send(bytes)`` as the station, ``pump()`` lets the vehicle handle it, ``wire()`` is
    what the vehicle sent back since the last call, ``cycle()`` runs one control cycle."""

    def __init__(self, plant=None, **vehicle_cfg):
        vc = {"wlen": 255, "link_timeout": 60.0, "chain_requests": False}
        vc.update(vehicle_cfg)
        self.cfg = defaults().with_values({"vehicle": vc, "controller": {"implementation": "core"}})
        self.wall = FakeWall()
        self.clock = ScaledClock(1.0, monotonic=self.wall, sleep=self.wall.sleep)
        self.veh_link, self.stn_link = memory_link_pair(clock=self.clock.now, sleep=self.clock.sleep)
        self.plant = plant or FakePlant()
        self.backend = SimBackend(self.plant)
        self.log = EventLog()
        self.v = Vehicle(self.cfg, self.veh_link, self.backend, clock=self.clock, log=self.log)
        self.v.watchdog.heard(self.clock.now())
        self.pump()
        self.wire()  # the watches' first requests

    def advance(self, dt):
        self.wall.t += dt

    def send(self, data):
        self.stn_link.write(bytes(data))
        self.pump()

    def pump(self):
        self.advance(0.05)  # 46 byte times at 9600 8O1: everything in flight has arrived
        self.v._idle(0.0)

    def wire(self):
        self.advance(0.05)
        return self.stn_link.read_available()

    def cycle(self, n=1, dt=0.4):
        for _ in range(n):
            self.advance(dt)
            self.v._cycle(self.clock.now())


class SilentSerial:
    """A serial link (not a MemoryLink, so the vehicle waits on it as on a port) whose station
    never answers: ``wait`` sleeps the fake wall clock the whole timeout; ``sent`` holds
    ``(loop time, bytes)`` of every write."""

    def __init__(self, clock, wall):
        self.clock, self.wall = clock, wall
        self.sent = []

    def write(self, data):
        self.sent.append((self.clock.now(), bytes(data)))

    def read_available(self):
        return b""

    def wait(self, timeout):
        self.wall.sleep(timeout)

    def close(self):
        pass

    def times_of(self, frame):
        return [t for t, d in self.sent if d == frame]


def serial_vehicle(backend=None, **vehicle_cfg):
    """A Vehicle on a :class:`SilentSerial` link and a fake wall clock; returns (vehicle, link).
    ``vehicle.run(duration=S)`` then runs S loop seconds at once, deterministically."""
    wall = FakeWall()
    clock = ScaledClock(1.0, monotonic=wall, sleep=wall.sleep)
    link = SilentSerial(clock, wall)
    cfg = defaults().with_values({"vehicle": vehicle_cfg})
    v = Vehicle(cfg, link, backend or SimBackend(FakePlant()), clock=clock, log=EventLog())
    return v, link


def board_vehicle(board, **vehicle_cfg):
    """A Vehicle on ``BoardBackend(board)``, a memory link and a fake wall clock, driven by
    hand: returns ``(vehicle, send(bytes), cycle(), wire())``; ``send`` delivers bytes as the
    station, ``cycle`` runs one control cycle 0.4 s later, ``wire`` is what the vehicle sent
    since the last call."""
    from astro.vehicle.backends import BoardBackend

    wall = FakeWall()
    clock = ScaledClock(1.0, monotonic=wall, sleep=wall.sleep)
    veh_link, stn_link = memory_link_pair(clock=clock.now, sleep=clock.sleep)
    vc = {"chain_requests": False, "link_timeout": 60.0, "wlen": 255}
    vc.update(vehicle_cfg)
    cfg = defaults().with_values({"vehicle": vc, "controller": {"implementation": "core"}})
    v = Vehicle(cfg, veh_link, BoardBackend(board), clock=clock, log=EventLog())
    v.watchdog.heard(clock.now())
    v._idle(0.0)
    wall.t += 0.05
    stn_link.read_available()  # the watches' first requests

    def send(data):
        stn_link.write(bytes(data))
        wall.t += 0.05
        v._idle(0.0)

    def cycle():
        wall.t += 0.4
        v._cycle(clock.now())

    def wire():
        wall.t += 0.05
        return stn_link.read_available()

    return v, send, cycle, wire
