"""Table 2.3.1 keyboard commands: effects on the station state and input validation."""

import os

import pytest

from astro.station.commands import COMMANDS, ESC, CommandError, execute, parse_values
from astro.station.state import StationState


def test_t_transmits_euler_and_r_sets_rate_gains():
    # GIVEN a station with desired angles entered (SPEC defect 1)
    s = StationState()
    execute(s, "e", "45 0")
    # WHEN t is pressed THEN the Euler message is sent and no gain changes
    assert execute(s, "t").sends == ("RXEULER",)
    assert s.gains.rate == [8, 8, 10]
    # WHEN r is given three values THEN the rate gains change and are sent
    out = execute(s, "r", "7 9 11")
    assert out.sends == ("RXRGAIN",)
    assert s.gains.rate == [7, 9, 11]


def test_e_stores_without_sending():
    s = StationState()
    out = execute(s, "e", "-30, 45")
    assert out.sends == ()
    assert s.euler_des == [-30, 45]


@pytest.mark.parametrize(
    "key,text,attr,expected,msg",
    [
        ("p", "9 9 9", "prop", [9, 9, 9], "RXPGAIN"),
        ("j", "0 255", "integral", [0, 255], "RXIGAIN"),
        ("l", "30,31,32", "depth", [30, 31, 32], "RXDPGAIN"),
    ],
)
def test_gain_commands_store_and_send(key, text, attr, expected, msg):
    s = StationState()
    out = execute(s, key, text)
    assert getattr(s.gains, attr) == expected
    assert out.sends == (msg,)


@pytest.mark.parametrize(
    "key,text,needle",
    [
        ("p", "256 8 8", "outside 0…255"),
        ("p", "-1 8 8", "outside 0…255"),
        ("p", "8 8", "needs 3"),
        ("j", "6 7 8", "needs 2"),
        ("r", "8 x 8", "'x' is not a whole number"),
        ("r", "8 8.5 8", "not a whole number"),
        ("e", "181 0", "roll 181 is outside"),
        ("e", "0 -91", "pitch -91 is outside"),
        ("e", "", "needs 2"),
        # only ASCII whole numbers, the field named: int() takes digit groups and other digits
        ("p", "1_0 2 3", "roll '1_0' is not a whole number"),
        ("p", "\u0663 2 3", "roll '\u0663' is not a whole number"),  # Arabic-Indic three
        ("e", "45 \uff10", "pitch '\uff10' is not a whole number"),  # full-width zero
        ("l", "40 40 ４０", "z '４０' is not a whole number"),
        ("r", "+ 8 8", "roll '\\+' is not a whole number"),
    ],
)
def test_invalid_input_is_refused_and_changes_nothing(key, text, needle):
    s = StationState()
    gains = s.gains
    before = (list(gains.prop), list(gains.rate), list(gains.integral), list(gains.depth),
              list(s.euler_des))
    with pytest.raises(CommandError, match=needle):
        execute(s, key, text)
    assert before == (gains.prop, gains.rate, gains.integral, gains.depth, s.euler_des)


def test_limits_are_accepted():
    s = StationState()
    execute(s, "e", "-180 90")
    assert s.euler_des == [-180, 90]
    execute(s, "e", "180 -90")
    assert s.euler_des == [180, -90]


def test_iris_steps_and_saturates():
    s = StationState()
    assert execute(s, "d").sends == ("RXCAMERA",)
    assert s.iris == 0
    for _ in range(20):
        execute(s, "i")
    assert s.iris == 15


def test_toggles_and_escape():
    s = StationState()
    execute(s, "s")
    execute(s, "o")
    assert s.display is True and s.alarm_sound is False
    assert execute(s, ESC).quit and s.quit


def test_file_name_validation(tmp_path):
    s = StationState()
    with pytest.raises(CommandError, match="empty"):
        execute(s, "a", "  ")
    with pytest.raises(CommandError, match="directory"):
        execute(s, "a", str(tmp_path))
    with pytest.raises(CommandError, match="does not exist"):
        execute(s, "a", str(tmp_path / "nope" / "x.dat"))
    (tmp_path / "old.dat").write_text("x")
    out = execute(s, "a", str(tmp_path / "old.dat"))
    assert "never overwritten" in out.note
    assert s.data_file == str(tmp_path / "old.dat")


def test_unknown_key_and_missing_input():
    s = StationState()
    with pytest.raises(CommandError, match="unknown command key"):
        execute(s, "z")
    with pytest.raises(CommandError, match="needs input"):
        execute(s, "p")


def test_every_table_2_3_1_key_is_bound():
    assert set("idsoaetprjl") | {ESC} == set(COMMANDS)
    assert parse_values(COMMANDS["l"], "1 2 3") == (1, 2, 3)


def test_file_name_in_an_unwritable_folder_is_refused():
    # GIVEN a name whose folder takes no new files WHEN `a` is given it THEN it is refused
    import pytest

    from astro.station.commands import CommandError, execute
    from astro.station.state import StationState

    s = StationState()
    with pytest.raises(CommandError, match="folder '/sys' is not writable"):
        execute(s, "a", "/sys/run.dat")
    assert s.data_file is None


def test_name_taken_warning_checks_both_files_of_the_pair(tmp_path):
    # GIVEN the CSV twin of a name exists (the .dat does not)
    from astro.station.commands import execute
    from astro.station.state import StationState

    (tmp_path / "run.csv").write_text("x\n")
    # WHEN `a` is given the name without extension THEN the warning names the taken file
    out = execute(StationState(), "a", str(tmp_path / "run"))
    assert f"{tmp_path / 'run.csv'} exists: a new name will be picked" in out.note


@pytest.mark.parametrize("name,needle", [(".dat", "has no file name before its extension"),
                                         (".CSV", "has no file name before its extension"),
                                         (".hidden.dat", "starts with '.' \\(a hidden file\\)"),
                                         (".hidden", "starts with '.' \\(a hidden file\\)"),
                                         (".txt", "starts with '.' \\(a hidden file\\)")])
def test_a_name_without_a_proper_file_name_is_refused_and_the_old_one_kept(tmp_path, name, needle):
    # GIVEN a station whose data file is run.dat
    s = StationState()
    execute(s, "a", str(tmp_path / "run.dat"))
    # WHEN `a` is given a name that would make hidden files THEN refused, run.dat kept
    with pytest.raises(CommandError, match=needle):
        execute(s, "a", str(tmp_path / name))
    assert s.data_file == str(tmp_path / "run.dat")


def test_s_while_taking_data_leaves_the_display_off():
    # GIVEN a station taking data (switch 8 on), its optional display off
    from astro.station.state import TKDATA

    s = StationState()
    s.switches |= TKDATA
    # WHEN s is pressed
    out = execute(s, "s")
    # THEN the display stays off (WPVSECS.C turns it off on every pass while TKDATA is set)
    # and the note says why
    assert s.display is False
    assert "stays off while taking data" in out.note
    # AND once data taking is over s toggles it as usual
    s.switches &= ~TKDATA
    execute(s, "s")
    assert s.display is True


def test_a_name_too_long_for_its_dump_is_refused_by_a(tmp_path):
    # GIVEN a 300-character name (each file of its dump is first written as .NAME.XXXXXXXX.tmp)
    s = StationState()
    # WHEN `a` is given it THEN it is refused now, not lost at dump time, and no name is kept
    with pytest.raises(CommandError, match="is too long.*File name too long"):
        execute(s, "a", str(tmp_path / ("b" * 300 + ".dat")))
    assert s.data_file is None


def test_the_longest_name_a_accepts_is_written_under_every_name_its_dump_may_use(tmp_path):
    # GIVEN the longest name `a` accepts in a folder of 255-character names
    from astro.station import datafile
    from astro.station.units import attitude_fn

    n = max(k for k in range(150, 256)
            if datafile.name_problem(str(tmp_path / ("b" * k + ".dat"))) is None)
    name = str(tmp_path / ("b" * n + ".dat"))
    execute(StationState(), "a", name)
    # WHEN its dump is a leftover cut short, written twice (so numbered), each with its CSV
    tagged = datafile.partial_name(datafile.partial_name(name, "leftover"))
    rows = [(2048,) * 7]
    written = [datafile.write_run(tagged, (0, 0), rows, 0.4, attitude_fn(14.0, 2048.0))
               for _ in range(2)]
    # THEN every file is written (no "File name too long" at dump time)
    assert written[1][0].endswith("_leftover_partial_1.dat")
    assert all(os.path.exists(f) for pair in written for f in pair)


def test_a_warns_of_a_dangling_symlink_under_a_name_of_the_pair(tmp_path):
    # GIVEN a symbolic link to nowhere under the CSV twin's name (the dump cannot use it)
    (tmp_path / "run.csv").symlink_to(tmp_path / "nowhere" / "q")
    # WHEN `a run.dat` THEN the warning names it as taken
    out = execute(StationState(), "a", str(tmp_path / "run.dat"))
    assert f"{tmp_path / 'run.csv'} exists: a new name will be picked" in out.note


@pytest.mark.parametrize("given", ["out.csv", "out.dat", "out"])
def test_a_confirms_the_pair_of_files_the_dump_will_write(tmp_path, given):
    # GIVEN an empty folder WHEN `a` names the run by its CSV, its 1990 file or its stem
    out = execute(StationState(), "a", str(tmp_path / given))
    # THEN the confirmation names both files written: out.dat and out.csv
    assert out.note == f"data files {tmp_path / 'out.dat'} and {tmp_path / 'out.csv'}"


def test_signed_ascii_whole_numbers_are_still_accepted():
    # GIVEN a station WHEN angles are typed with signs and leading zeros THEN they are taken
    s = StationState()
    execute(s, "e", "+045, -010")
    assert s.euler_des == [45, -10]


def test_a_huge_whole_number_is_refused_in_one_short_line():
    # GIVEN a gain of 5000 digits (beyond int()'s digit limit) WHEN typed
    with pytest.raises(CommandError) as info:
        execute(StationState(), "p", "9" * 5000 + " 8 8")
    # THEN the refusal names the field, in one short line
    msg = str(info.value)
    assert msg.startswith("roll 999") and "\n" not in msg and len(msg) < 100
    # and a long one int() still converts is refused by its range, shortened too
    with pytest.raises(CommandError, match="roll 9{40}… is outside 0…255") as info:
        execute(StationState(), "p", "9" * 300 + " 8 8")
    assert len(str(info.value)) < 100


@pytest.mark.parametrize("tok", ["9" * 400, "-" + "9" * 400, "9" * 400 + ".5"])
def test_a_decimal_number_too_long_to_be_finite_is_refused_naming_the_field(tok):
    # GIVEN a number of 400 digits, which float() turns into inf
    from astro.station.commands import decimal_number

    # WHEN it is read as a script's time  THEN it is refused, the field named, shortened
    with pytest.raises(CommandError) as e:
        decimal_number(tok, "wait")
    msg = str(e.value)
    assert msg.startswith("wait '") and "too large" in msg and len(msg) < 120


def test_a_wait_of_400_digits_does_not_wait_forever():
    # GIVEN the script line `wait 999…9` (400 digits)  WHEN parsed
    from astro.station import script

    # THEN it is refused (before: ('time', inf), a wait that never ends)
    with pytest.raises(script.ScriptError, match="too large"):
        script.parse("wait " + "9" * 400)
