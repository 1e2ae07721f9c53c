"""Fly a recorded sequence of raw samples through the controller core and print what it does.

The sequence is a short pool run made on the simulated vehicle (astro_core.Plant): the
vehicle starts level, the desired roll is set to 45° (RXEULER) with power, P, D, I and depth
control engaged (switch byte 0xEC, SPEC §3), and each 0.40 s cycle's raw gauge and gyro
counts are recorded. Replaying those counts through `astro_core.step()` shows the estimated
roll and pitch (Eq. (5)–(6)) and the eight thruster commands (LSX USX LPX UPX LY UY SZ PZ)
the thesis-profile controller issues for them. Usage: python3 examples/fly_recorded.py [SECONDS]
"""

import sys

import astro_core

CYCLE_S = 0.40  # the thesis's control period: 0.40 s measured (§3.4, §4.0; "about 0.4 seconds", §6.0)


def record(seconds: float, seed: int = 0) -> list[tuple[list[int], list[int]]]:
    """Record raw (gauges, gyros) counts of a closed-loop 45° roll step on the simulator."""
    plant = astro_core.Plant(seed=seed)
    ctl = astro_core.Controller()
    ctl.set_panel(0xEC)
    ctl.set_euler(roll=45, pitch=0)
    reading = plant.step([0] * 8, CYCLE_S)
    samples = []
    # the whole cycles in `seconds`; the 1e-9 because 1.2 / 0.4 is 2.9999999999999996 in
    # floating point, and 1.2 s holds 3 cycles (as run_closed_loop counts them)
    for _ in range(int(seconds / CYCLE_S + 1e-9)):
        samples.append((list(reading.gauges), list(reading.gyros)))
        out = astro_core.step(ctl, gauges=reading.gauges, gyros=reading.gyros,
                              thc=[128] * 3, rhc=[128] * 3)
        reading = plant.step(list(out.motors), CYCLE_S)
    return samples


def usage_error(message: str) -> None:
    print(f"{sys.argv[0]}: {message}", file=sys.stderr)
    sys.exit(2)


def seconds_arg(argv: list[str]) -> float:
    """SECONDS (default 20), or exit 2 with one line saying what was wrong; -h or --help
    prints this script's description and exits 0."""
    if len(argv) > 1 and argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0)
    if len(argv) > 2:
        usage_error("usage: [SECONDS]")
    from astro.station.commands import CommandError, decimal_number

    try:  # ASCII digits as the station reads them: not '2_0', '４' or '1e3'
        seconds = decimal_number(argv[1], "SECONDS") if len(argv) > 1 else 20.0
    except CommandError:
        usage_error(f"SECONDS must be a number, got {argv[1]!r}")
    # at least one whole cycle, else there is nothing to replay (1e-9 as in record())
    if not CYCLE_S - 1e-9 <= seconds <= 3600:
        usage_error(f"SECONDS must be in {CYCLE_S:.2f}..3600 (at least one {CYCLE_S:.2f} s cycle), "
                    f"got {argv[1]}")
    return seconds


def main() -> None:
    from astro.cli_support import tolerant_output

    tolerant_output()  # an ASCII-only stdout prints `roll?` rather than failing on the °
    seconds = seconds_arg(sys.argv)
    ctl = astro_core.Controller()
    ctl.set_panel(0xEC)
    ctl.set_euler(roll=45, pitch=0)
    print(" time   roll°  pitch°   LSX USX LPX UPX  LY  UY  SZ  PZ")
    for n, (gauges, gyros) in enumerate(record(seconds)):
        out = astro_core.step(ctl, gauges=gauges, gyros=gyros, thc=[128] * 3, rhc=[128] * 3)
        motors = " ".join(f"{m:3d}" for m in out.motors)
        print(f"{n * CYCLE_S:5.1f} {out.roll:7.1f} {out.pitch:7.1f}   {motors}")


if __name__ == "__main__":
    try:
        main()
    except BrokenPipeError:  # `| head`: the reader has all it wanted
        sys.stderr.close()
        sys.exit(0)
