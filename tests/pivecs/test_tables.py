"""The two tables are the 1990 PVASTRO.MSG / PVSECS.MSG, and an extension is only a new entry."""

import pytest

from astro.pivecs import (
    STATION_TABLE,
    VEHICLE_TABLE,
    Endpoint,
    ManualClock,
    MessageSpec,
    Parser,
    RawBytes,
    Side,
    memory_link_pair,
)

# header bytes exactly as the #defines of PVASTRO.MSG and PVSECS.MSG
PVASTRO_MSG = {
    "COMTEST": 0x00, "COMAOK": 0x08, "SHUTDN": 0x10, "STOP": 0x18,
    "TXSTATS": 0x68, "TXPGAUGE": 0x70, "TXGYROS": 0x78, "TXCOUNT": 0x80,
    "RXTHC": 0xA3, "RXRHC": 0xAB, "RXSPANEL": 0xB1, "RXCAMERA": 0xB9, "RXEULER": 0xC4,
    "RXPGAIN": 0xCB, "RXRGAIN": 0xD3, "RXIGAIN": 0xDA, "RXDPGAIN": 0xE3,
}  # fmt: skip
PVSECS_MSG = {
    "COMTEST": 0x00, "COMAOK": 0x08, "SHUTDN": 0x10, "STOP": 0x18,
    "TXTHC": 0x50, "TXRHC": 0x58, "TXSPANEL": 0x60, "TXEULER": 0x68, "TXPGAIN": 0x70,
    "TXRGAIN": 0x78, "TXIGAIN": 0x80, "TXDPGAIN": 0x88,
    "RXSTATS": 0xB1, "RXPGAUGE": 0xBF, "RXGYROS": 0xC6, "RXCOUNT": 0xCA,
}  # fmt: skip


@pytest.mark.parametrize("table,listing", [(VEHICLE_TABLE, PVASTRO_MSG), (STATION_TABLE, PVSECS_MSG)])
def test_tables_are_the_1990_headers(table, listing):
    assert {s.name: s.header for s in table} == listing
    # every other header byte is the BADMSG placeholder
    assert sum(s is not None for s in table.by_header) == len(listing)


@pytest.mark.parametrize("table", [VEHICLE_TABLE, STATION_TABLE])
def test_requests_answer_with_a_message_of_the_other_table(table):
    other = STATION_TABLE if table is VEHICLE_TABLE else VEHICLE_TABLE
    requests = [s for s in table if s.is_request]
    assert requests, "each side answers some requests"
    for spec in requests:
        assert spec.length == 0
        assert spec.answers in other and other[spec.answers].length > 0


def test_direction_names_the_sender_first():
    assert VEHICLE_TABLE["RXTHC"].direction == "station->vehicle"
    assert STATION_TABLE["RXGYROS"].direction == "vehicle->station"


def test_unknown_name_error_lists_what_the_side_recognises():
    with pytest.raises(KeyError, match="RXTHC"):
        STATION_TABLE["RXTHC"]


def test_duplicate_numbers_are_rejected():
    with pytest.raises(ValueError, match="message number 20"):
        VEHICLE_TABLE.extended(MessageSpec(20, "RXOTHER", RawBytes(2), Side.VEHICLE))


def test_extension_is_one_new_entry_and_no_new_code_path():
    # GIVEN an extension message 5 with 2 data bytes added to the station's table only
    ext = STATION_TABLE.extended(MessageSpec(5, "RXHEARTBT", RawBytes(2), Side.STATION, doc="heartbeat"))
    assert VEHICLE_TABLE["COMTEST"] and "RXHEARTBT" not in STATION_TABLE  # 1990 tables unchanged
    # WHEN a vehicle sends it THEN an extended station's parser and endpoint deliver it
    clock = ManualClock()
    a, b = memory_link_pair(clock=clock)
    vehicle = Endpoint(Side.VEHICLE, a, send_table=ext)
    station = Endpoint(Side.STATION, b, recv_table=ext)
    got = []
    station.on("RXHEARTBT", lambda m: got.append(m.value))
    vehicle.send("RXHEARTBT", b"\x01\x02")
    assert station.poll_until(lambda: got, timeout=1.0)
    assert got == [b"\x01\x02"]
    # AND a 1990 station counts the same frame as bad bytes, keeps parsing the next message
    old = Parser(STATION_TABLE)
    frames = old.feed_frames(ext["RXHEARTBT"].encode(b"\x01\x02") + STATION_TABLE["RXCOUNT"].encode(7), 0.0)
    assert frames == [b"\xca\x00\x07"]
    assert old.stats.bad == 3 and old.stats.accounted()
