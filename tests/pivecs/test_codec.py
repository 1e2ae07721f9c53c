"""Header formula, SPEC §4 test vectors and payload round trips of every message of both tables."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from astro.pivecs import (
    STATION_TABLE,
    VEHICLE_TABLE,
    Euler,
    Gauges,
    Gyros,
    Status,
    SwitchPanel,
    header,
    split_header,
)

ALL_SPECS = [*VEHICLE_TABLE, *STATION_TABLE]
SPEC_IDS = [f"{s.receiver.value}:{s.name}" for s in ALL_SPECS]


def test_header_formula_and_inverse_cover_every_byte():
    # GIVEN every header byte WHEN split and rebuilt THEN it is the same byte
    for byte in range(256):
        number, length = split_header(byte)
        assert 0 <= number <= 31 and 0 <= length <= 7
        assert header(number, length) == byte
    # the PVASTRO.MSG worked example: message 26 with 3 data bytes is D3
    assert header(26, 3) == 0xD3
    assert header(24, 6) == 0xC6  # the PVSECS.MSG example


@pytest.mark.parametrize("number,length", [(32, 0), (-1, 0), (0, 8), (3, -1), (1.0, 0)])
def test_header_rejects_out_of_range(number, length):
    with pytest.raises(ValueError, match="message number|data length"):
        header(number, length)


@pytest.mark.parametrize("byte", [-1, 256, "A"])
def test_split_header_rejects_non_bytes(byte):
    with pytest.raises(ValueError, match="header must be a byte"):
        split_header(byte)


SPEC_VECTORS = [
    (VEHICLE_TABLE, "RXEULER", Euler(-30, 45), "C4 1E 2D 01 00"),
    (STATION_TABLE, "RXPGAUGE", Gauges(2048, 2049, 2100, 4095), "BF 80 00 80 01 34 8F FF"),
    (STATION_TABLE, "RXGYROS", Gyros(2048, 0, 4095), "C6 80 00 00 00 F0 FF"),
    (STATION_TABLE, "RXCOUNT", 1000, "CA 03 E8"),
    (
        VEHICLE_TABLE,
        "RXSPANEL",
        SwitchPanel.MAIN_POWER | SwitchPanel.P | SwitchPanel.D | SwitchPanel.INTEGRAL | SwitchPanel.DEPTH,
        "B1 EC",
    ),
]


@pytest.mark.parametrize("table,name,value,wire", SPEC_VECTORS, ids=[v[1] for v in SPEC_VECTORS])
def test_spec_section4_vectors(table, name, value, wire):
    # GIVEN a SPEC §4 vector WHEN encoded THEN the exact bytes; WHEN decoded THEN the value
    frame = bytes.fromhex(wire)
    spec = table[name]
    assert spec.encode(value) == frame
    assert spec.decode(frame[1:]) == value


def test_gauges_decode_as_tx_pgauge_packs_not_as_1990_rx_pgauge():
    # SPEC §3.1 defect 3: RX_PGauge shifted the high byte through a Byte temporary, losing
    # the high nibble. GIVEN gauges above 255 THEN our decode returns them intact.
    data = STATION_TABLE["RXPGAUGE"].codec.encode(Gauges(0xABC, 0x123, 0xFED, 0x456))
    tmp = data
    rx_1990_g1 = ((tmp[0] << 4) & 0xFF) + tmp[1]  # Byte temp = tmp<<4
    assert STATION_TABLE["RXPGAUGE"].decode(data) == Gauges(0xABC, 0x123, 0xFED, 0x456)
    assert rx_1990_g1 != 0xABC  # the defect really would have bitten here


def test_euler_sign_byte_any_nonzero_means_negative():
    # RX_Euler tests `tmp > 0`: any non-zero sign byte makes the angle negative
    assert VEHICLE_TABLE["RXEULER"].decode(bytes([10, 20, 0xFF, 0])) == Euler(-10, 20)


def test_camera_iris_ignores_high_nibble():
    assert VEHICLE_TABLE["RXCAMERA"].decode(b"\xa7") == 7  # RX_Camera: data & 0x0F


def test_status_bits_are_the_pvsecs_h_names():
    assert Status(0x01) is Status.DUMPING
    assert Status.CONTROL_LEAK == 0x04 and Status.CAMERA_LEAK == 0x02 and Status.BATTERY_LEAK == 0x08
    assert STATION_TABLE["RXSTATS"].decode(b"\x05") == Status.DUMPING | Status.CONTROL_LEAK


@pytest.mark.parametrize(
    "table,name,bad,match",
    [
        (STATION_TABLE, "RXPGAUGE", (4096, 0, 0, 0), "Gauges.g1"),
        (STATION_TABLE, "RXGYROS", (0, -1, 0), "Gyros.pitch"),
        (STATION_TABLE, "RXGYROS", (0, 0), "3 counts"),
        (VEHICLE_TABLE, "RXEULER", (0, 256), "Euler.pitch"),
        (VEHICLE_TABLE, "RXTHC", (0, 0, 300), "Translation.z"),
        (VEHICLE_TABLE, "RXCAMERA", 16, "iris"),
        (STATION_TABLE, "RXCOUNT", 65536, "count"),
        (VEHICLE_TABLE, "RXSPANEL", 256, "SwitchPanel"),
        (VEHICLE_TABLE, "TXSTATS", 1, "no data"),
        (VEHICLE_TABLE, "RXEULER", (1, 2, 3), "roll, pitch"),
        (STATION_TABLE, "RXGYROS", None, "RXGYROS: cannot encode None"),
        (VEHICLE_TABLE, "RXTHC", 5, "RXTHC: cannot encode 5"),
        # a numpy integer out of range, a bool (numpy's too) and a float are no counts
        # (numpy 2 shows numpy scalars as np.int64(4096), numpy 1 as 4096)
        (STATION_TABLE, "RXPGAUGE", np.array([4096, 0, 0, 0], dtype=np.int64), r"Gauges.g1 must be an int 0..4095, got (np\.int64\()?4096"),
        (STATION_TABLE, "RXGYROS", (0, True, 0), r"Gyros.pitch must be an int 0..4095, got True"),
        (VEHICLE_TABLE, "RXEULER", (np.True_, 0), r"Euler.roll must be an int of degrees −255..255, got (np\.True_|True)$"),
        (VEHICLE_TABLE, "RXTHC", (0, np.float64(1.0), 0), r"Translation.y must be an int 0..255, got (np\.float64\(1\.0\)|1\.0)$"),
        (STATION_TABLE, "RXCOUNT", 2048.0, "count must be an int 0..65535, got 2048.0"),
    ],
)
def test_encoders_name_the_bad_field(table, name, bad, match):
    with pytest.raises(ValueError, match=match):
        table[name].encode(bad)


@pytest.mark.parametrize(
    "table,name,value,plain",
    [
        (STATION_TABLE, "RXPGAUGE", Gauges(*np.array([2048, 2049, 2100, 4095])), (2048, 2049, 2100, 4095)),
        (STATION_TABLE, "RXGYROS", np.array([2048, 0, 4095], dtype=np.uint16), (2048, 0, 4095)),
        (VEHICLE_TABLE, "RXEULER", Euler(np.int32(-30), np.int32(45)), (-30, 45)),
        (STATION_TABLE, "RXCOUNT", np.uint16(65535), 65535),
        (VEHICLE_TABLE, "RXTHC", np.arange(3, dtype=np.uint8), (0, 1, 2)),
        (VEHICLE_TABLE, "RXCAMERA", np.int8(15), 15),
        (VEHICLE_TABLE, "RXSPANEL", np.uint8(0xEC), 0xEC),
    ],
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_encoders_take_numpy_integers_in_range(table, name, value, plain):
    # GIVEN a value in range made of numpy integer scalars (what arrays and their sums give)
    # WHEN encoded THEN the frame is that of the same value in Python ints
    assert table[name].encode(value) == table[name].encode(plain)


@pytest.mark.parametrize("spec", ALL_SPECS, ids=SPEC_IDS)
@given(data=st.data())
def test_every_message_round_trips(spec, data):
    # GIVEN any data bytes of the right length WHEN decoded, re-encoded and decoded again
    # THEN the value is unchanged and the frame is header + length data bytes
    raw = data.draw(st.binary(min_size=spec.length, max_size=spec.length))
    value = spec.decode(raw)
    frame = spec.encode(value)
    assert frame[0] == spec.header and len(frame) == spec.size
    assert spec.decode(frame[1:]) == value


@given(st.tuples(*[st.integers(0, 4095)] * 4))
def test_gauge_counts_round_trip(values):
    spec = STATION_TABLE["RXPGAUGE"]
    assert spec.decode(spec.encode(values)[1:]) == values


@given(st.tuples(*[st.integers(0, 4095)] * 3))
def test_gyro_counts_round_trip(values):
    spec = STATION_TABLE["RXGYROS"]
    assert spec.decode(spec.encode(values)[1:]) == values


@given(st.integers(-255, 255), st.integers(-255, 255))
def test_euler_round_trip(roll, pitch):
    spec = VEHICLE_TABLE["RXEULER"]
    frame = spec.encode((roll, pitch))
    assert frame[1:3] == bytes((abs(roll), abs(pitch)))  # magnitudes first, then sign bytes
    assert spec.decode(frame[1:]) == (roll, pitch)
