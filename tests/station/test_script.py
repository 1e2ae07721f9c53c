"""Headless script format: every line checked up front, errors name the line."""

import pytest

from astro.station.script import ScriptError, parse

GOOD = """
# a data-taking run
switch power on
key p 8 8 8      # gains
key e 45 0
key t
key a run.dat
thc 0 -5 10
wait 2.5
wait heard 10
wait roll 35 55 20
wait dump
print
quit
"""


def test_good_script_parses_to_steps():
    steps = parse(GOOD)
    assert [s.verb for s in steps] == [
        "switch", "key", "key", "key", "key", "thc", "wait", "wait", "wait", "wait", "print", "quit",
    ]
    assert steps[0].args == ("power", "on") and steps[0].line == 3
    assert steps[2].args == ("e", "45 0")
    assert steps[5].args == (0, -5, 10)
    assert steps[6].args == ("time", 2.5)
    assert steps[8].args == ("roll", 35.0, 55.0, 20.0)
    assert steps[9].args == ("dump", 300.0)


@pytest.mark.parametrize(
    "line,needle",
    [
        ("swich power on", "unknown step 'swich'"),
        ("switch warp on", "unknown switch 'warp'"),
        ("switch power maybe", "on, off or toggle"),
        ("key p 300 8 8", "outside 0…255"),
        ("key e 0 95", "pitch 95 is outside"),
        ("key z", "unknown key 'z'"),
        ("key t 5", "takes no values"),
        ("key a run.dat extra", "key a takes one file name, got 2 words"),
        ("thc 0 0 200", "outside −128…127"),
        ("wait -1", "negative"),
        ("wait heard -5", "wait heard timeout -5 is negative"),
        ("wait dump -1", "wait dump timeout -1 is negative"),
        ("wait roll 0 10 -3", "wait roll timeout -3 is negative"),
        ("wait depth 1 2 -0.5", "wait depth timeout -0.5 is negative"),
        ("wait soon", "not a number"),
        ("wait roll 50 40", "above high bound"),
        ("print now", "takes no arguments"),
        # only ASCII numbers, as docs/station.md promises (int() and float() take more)
        ("key p 1_0 2 3", "roll '1_0' is not a whole number"),
        ("key p \u0663 2 3", "roll '\u0663' is not a whole number"),
        ("thc 1_0 0 0", "x '1_0' is not a whole number"),
        ("rhc 0 \u0663 0", "pitch '\u0663' is not a whole number"),
        ("wait 1_0", "wait '1_0' is not a number"),
        ("wait \u0663", "wait '\u0663' is not a number"),
        ("wait 1e3", "wait '1e3' is not a number"),
        ("wait heard 2_0", "timeout '2_0' is not a number"),
        ("wait roll \uff11 5", "low bound '\uff11' is not a number"),
        ("wait roll 0 inf", "high bound 'inf' is not a number"),
        ("wait nan", "wait 'nan' is not a number"),
    ],
)
def test_bad_line_is_reported_with_its_number(line, needle):
    with pytest.raises(ScriptError, match=needle) as info:
        parse("switch power on\n" + line, "run.txt")
    assert str(info.value).startswith("run.txt:2:")


def test_decimal_times_and_signed_bounds_are_accepted():
    # GIVEN the decimal forms docs/station.md shows WHEN parsed THEN kept as numbers
    steps = parse("wait 2.5\nwait .5\nwait 3.\nwait roll -10 +10.25 4\nthc -5 +5 0\n")
    assert [s.args for s in steps] == [("time", 2.5), ("time", 0.5), ("time", 3.0),
                                       ("roll", -10.0, 10.25, 4.0), (-5, 5, 0)]


def test_a_zero_timeout_is_allowed():
    # GIVEN wait forms with a zero timeout (check once, do not wait) WHEN parsed THEN kept
    steps = parse("wait heard 0\nwait dump 0\nwait pitch -5 5 0\n")
    assert [s.args[-1] for s in steps] == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("key", ["esc", "ESC", "escape", "ctrl-q", "ctrl+q", "^q"])
def test_a_key_that_leaves_the_station_is_refused_with_a_pointer_to_quit(key):
    # GIVEN a script whose second line presses a leave key (which would end the run
    # silently, exit 0, skipping the steps after it)
    text = f"switch power on\nkey {key}\nswitch p on\n"
    # WHEN it is checked THEN that line is refused up front, saying to write quit instead
    with pytest.raises(ScriptError) as info:
        parse(text, "run.txt")
    msg = str(info.value)
    assert msg.startswith("run.txt:2:") and "leave the station" in msg and "write quit" in msg
    assert len(msg.splitlines()) == 1


def test_a_script_file_starting_with_a_byte_order_mark_loads(tmp_path):
    # GIVEN a script saved by Windows Notepad (UTF-8 with a byte-order mark)
    from astro.station.script import load

    f = tmp_path / "s.txt"
    f.write_bytes(b"\xef\xbb\xbfswitch power on\n")
    # WHEN loaded THEN its first step is read as if the mark were not there
    assert [(s.verb, s.args) for s in load(str(f))] == [("switch", ("power", "on"))]
