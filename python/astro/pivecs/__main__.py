"""PIVECS command-line tools: ``python -m astro.pivecs {bridge,decode,monitor} …``.

* ``bridge``: two pseudo-terminals joined back to back; prints their paths, relays until
  Ctrl-C. Run ``astro-vehicle --port A`` and ``astro-run --port B`` on them.
* ``decode``: hex bytes (arguments or stdin) → the messages one side would receive.
* ``monitor``: open a port read-only and print what arrives, decoded for one side.
"""

from __future__ import annotations

import argparse
import sys
import time

from astro.cli_support import ExitingParser, OutputError, output_failed, write_output

from .links import LinkError, PtyBridge, open_serial
from .parser import Parser
from .tables import Side, table_for


def _side(text: str) -> Side:
    try:
        return Side(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"side must be 'vehicle' or 'station', not {text!r}") from None


def _baud(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"baud must be a whole number of bit/s, not {text!r}") from None
    if not 50 <= v <= 4_000_000:
        raise argparse.ArgumentTypeError(f"baud must be in 50..4000000 bit/s, not {v}")
    return v


def _show(parser: Parser, data: bytes, now: float, out) -> None:
    lines = [f"{now:10.3f}  {msg.frame.hex(' ').upper():24}  {msg.name:9} {msg.value!r}\n"
             for msg in parser.feed(data, now)]
    if lines:  # one write for what one read decoded
        write_output("".join(lines), out)


def cmd_bridge(args, out) -> int:
    with PtyBridge(baudrate=args.baud) as bridge:
        pace = f"paced at {args.baud} baud" if args.baud else "unpaced"
        write_output(f"{bridge.port_a} <-> {bridge.port_b}  ({pace}; Ctrl-C to stop)\n", out)
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            pass
    return 0


def cmd_decode(args, out) -> int:
    text = " ".join(args.hex) if args.hex else sys.stdin.read()
    try:
        data = bytes.fromhex(text.replace(",", " "))
    except ValueError as exc:
        print(f"error: not hex bytes: {exc}", file=sys.stderr)
        return 2
    parser = Parser(table_for(args.side))
    _show(parser, data, 0.0, out)
    parser.flush()
    st = parser.stats
    write_output(f"{st.messages} messages, {st.bad} bad bytes, {st.dropped_bytes} bytes of an "
                 "incomplete message\n", out)
    return 0


def cmd_monitor(args, out) -> int:
    try:
        link = open_serial(args.port, baudrate=args.baud)
    except (LinkError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    parser = Parser(table_for(args.side))
    t0 = time.monotonic()
    try:
        while True:
            link.wait(0.1)
            now = time.monotonic() - t0
            data = link.read_available()
            if data:
                _show(parser, data, now, out)
            else:
                parser.expire(now)
    except KeyboardInterrupt:
        st = parser.stats
        write_output(f"{st.bytes_in} bytes: {st.messages} messages, {st.bad} bad, "
                     f"{st.dropped} dropped\n", out)
        return 0
    except LinkError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        link.close()


PROG = "python -m astro.pivecs"


def main(argv=None, out=None) -> int:
    """Run one tool; its output goes to ``out`` (default: stdout, looked up now). A reader
    that closes the pipe (``| head``) ends it quietly, status 0; any other failure to write
    is one line and status 1 (cli_support.write_output)."""
    ap = ExitingParser(prog=PROG, description="PIVECS tools (docs/pivecs.md)")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="{bridge,decode,monitor}")
    b = sub.add_parser("bridge", help="two pseudo-terminals joined back to back")
    b.add_argument("--baud", type=_baud, default=None, help="pace the relay at this rate (bit/s, 11 bits a byte)")
    d = sub.add_parser("decode", help="decode hex bytes as one side's parser would")
    d.add_argument("side", type=_side, help="the receiving side: vehicle or station")
    d.add_argument("hex", nargs="*", help="hex bytes, e.g. C4 1E 2D 01 00 (default: stdin)")
    m = sub.add_parser("monitor", help="print what arrives on a port, decoded")
    m.add_argument("side", type=_side, help="whose table to decode with: vehicle or station")
    m.add_argument("port", help="device path or pyserial URL")
    m.add_argument("--baud", type=_baud, default=9600, help="bit/s (default 9600, 8O1)")
    args = ap.parse_args(argv)
    try:
        return {"bridge": cmd_bridge, "decode": cmd_decode, "monitor": cmd_monitor}[args.cmd](args, out)
    except OutputError as e:
        return output_failed(PROG, e)


if __name__ == "__main__":
    raise SystemExit(main())
