"""Shared TOML configuration (astro.config): schema, validation messages, registration."""

import sys
import types

import pytest

from astro import config as c


def test_defaults_are_the_thesis_values():
    # GIVEN no file  WHEN defaults are read  THEN thesis cycle, WLEN 5, Table 5.2.1 gains, 9600 8O1
    cfg = c.load(None)
    assert cfg.vehicle.period == 0.40
    assert cfg.vehicle.wlen == 5
    assert cfg.vehicle.link_timeout == 1.0
    assert cfg.gains.p == (8, 8, 8) and cfg.gains.d == (8, 8, 10)
    assert cfg.gains.i == (6, 7) and cfg.gains.depth == (40, 40, 40)
    assert (cfg.link.baud, cfg.link.parity, cfg.link.stopbits) == (9600, "odd", 1)


def test_file_values_override_defaults_and_keep_the_rest(tmp_path):
    f = tmp_path / "astro.toml"
    f.write_text("[vehicle]\nperiod = 0.005\n[gains]\np = [9, 9, 9]\n", encoding="utf-8")
    cfg = c.load(f)
    assert cfg.vehicle.period == 0.005  # 200 Hz is allowed
    assert cfg.gains.p == (9, 9, 9)
    assert cfg.gains.d == (8, 8, 10)
    assert cfg["vehicle"]["wlen"] == 5
    assert cfg.source == str(f)


def test_integers_are_accepted_for_float_keys():
    assert c.load(text="[vehicle]\nperiod = 1\n").vehicle.period == 1.0


@pytest.mark.parametrize("text, words", [
    ("[vehicle]\nperiod = 0.0001\n", ["vehicle.period", "0.004..10.0", "(s)"]),
    ("[vehicle]\nwlen = 0\n", ["vehicle.wlen", "1..255"]),
    ("[gains]\np = [8, 8, 300]\n", ["gains.p[2]", "300", "0..255"]),
    ("[gains]\ni = [6]\n", ["gains.i", "list of 2"]),
    ("[link]\nparity = \"mark\"\n", ["link.parity", "'odd'"]),
    ("[vehicle]\nperiod = \"fast\"\n", ["vehicle.period", "must be a number"]),
    ("[vehicle]\nchain_requests = 1\n", ["vehicle.chain_requests", "must be true or false"]),
    ("[gains]\np = [8, 8, 8.5]\n", ["gains.p[2]", "integer"]),
])
def test_bad_values_name_the_key_and_the_allowed_range(text, words):
    with pytest.raises(c.ConfigError) as e:
        c.load(text=text)
    for w in words:
        assert w in str(e.value)


def test_unknown_key_and_section_suggest_the_near_miss():
    with pytest.raises(c.ConfigError, match=r"unknown key vehicle\.perod .*did you mean vehicle\.period"):
        c.load(text="[vehicle]\nperod = 0.4\n")
    with pytest.raises(c.ConfigError, match=r"unknown section \[vehicel\].*did you mean \[vehicle\]"):
        c.load(text="[vehicel]\nperiod = 0.4\n")


def test_bad_toml_and_missing_file_are_config_errors(tmp_path):
    with pytest.raises(c.ConfigError, match="not valid TOML"):
        c.load(text="[vehicle\n")
    with pytest.raises(c.ConfigError, match="does not exist"):
        c.load(tmp_path / "none.toml")
    with pytest.raises(c.ConfigError, match="must be a \\[section\\] table"):
        c.load(text="period = 0.4\n")


def test_a_section_registered_elsewhere_validates_like_ours():
    # GIVEN another module registers [demo]  WHEN a file uses it  THEN it is validated too
    sec = c.register(c.Section("demo_reg", "test section", [
        c.Key("rate", float, 5.0, "a rate", unit="Hz", range=(1.0, 10.0))]), replace=True)
    try:
        assert c.load(text="[demo_reg]\nrate = 2\n")["demo_reg"]["rate"] == 2.0
        assert c.defaults().demo_reg.rate == 5.0
        with pytest.raises(c.ConfigError, match=r"demo_reg\.rate = 11.0 is outside 1.0..10.0 \(Hz\)"):
            c.load(text="[demo_reg]\nrate = 11.0\n")
    finally:
        c._REGISTRY.pop(sec.name)


def test_a_section_module_is_imported_on_demand(monkeypatch):
    # GIVEN the convention astro.<section>.config registers [<section>] when imported
    pkg = types.ModuleType("astro.lazysec")
    pkg.__path__ = []
    mod = types.ModuleType("astro.lazysec.config")

    def _register():
        c.register(c.Section("lazysec", "lazy", [c.Key("n", int, 1, "n", range=(0, 3))]),
                   replace=True)

    import importlib
    real_import = importlib.import_module

    def fake_import(name, *a):
        if name == "astro.lazysec.config":
            _register()
            sys.modules[name] = mod
            return mod
        return real_import(name, *a)

    monkeypatch.setattr(c.importlib, "import_module", fake_import)
    try:
        # WHEN a file names [lazysec] before anyone imported it  THEN it loads and validates
        assert c.load(text="[lazysec]\nn = 3\n")["lazysec"]["n"] == 3
    finally:
        c._REGISTRY.pop("lazysec", None)
        sys.modules.pop("astro.lazysec.config", None)


def test_registering_a_taken_name_or_a_bad_default_is_refused():
    with pytest.raises(ValueError, match="already registered"):
        c.register(c.Section("vehicle", "again", []))
    with pytest.raises(c.ConfigError, match="outside"):
        c.Key("x", int, 7, "x", range=(0, 5))


def test_describe_is_a_valid_file_of_the_defaults():
    text = c.describe()
    assert "[vehicle]" in text and "0.004..10.0 (s)" in text
    assert c.load(text=text).as_dict() == c.defaults().as_dict()


def test_with_values_validates_overrides():
    cfg = c.defaults().with_values({"vehicle": {"time_scale": 10}})
    assert cfg.vehicle.time_scale == 10.0
    with pytest.raises(c.ConfigError, match="vehicle.time_scale"):
        c.defaults().with_values({"vehicle": {"time_scale": 0}})


@pytest.mark.parametrize("text, message", [
    ("[vehicle]\nwlen = \"x\"\n", "vehicle.wlen = 'x' must be an integer in 1..255 (messages)"),
    ("[vehicle]\nwlen = 1.5\n", "vehicle.wlen = 1.5 must be an integer in 1..255 (messages)"),
    ("[vehicle]\nperiod = \"fast\"\n", "vehicle.period = 'fast' must be a number in 0.004..10.0 (s)"),
    ("[vehicle]\nchain_requests = 1\n", "vehicle.chain_requests = 1 must be true or false"),
    ("[link]\nport = 5\n", "link.port = 5 must be a string"),
    ("[link]\nparity = 1\n", "link.parity = 1 must be a string, one of 'none', 'odd', 'even'"),
    ("[gains]\np = [8, 8, 8.5]\n", "gains.p[2] = 8.5 must be an integer in 0..255"),
    ("[gains]\np = 3\n", "gains.p = 3 must be a list of 3 integers, each 0..255"),
])
def test_type_errors_read_as_english(text, message):
    with pytest.raises(c.ConfigError) as e:
        c.load(text=text)
    assert str(e.value) == f"<text>: {message}"
    assert " a integer" not in str(e.value) and "true/falses" not in str(e.value)


@pytest.mark.parametrize("typ", [int, float, bool, str])
def test_every_type_error_has_the_right_article(typ):
    wrong = {int: "x", float: "x", bool: 1, str: 1}[typ]
    key = c.Key("k", typ, {int: 1, float: 1.0, bool: True, str: "s"}[typ], "help")
    with pytest.raises(c.ConfigError) as e:
        key.check(wrong, "s.k")
    msg = str(e.value)
    assert msg.startswith(f"s.k = {wrong!r} must be ")
    assert msg.split(" must be ")[1] in ("an integer", "a number", "true or false", "a string")


@pytest.mark.parametrize("name", ["..x", ".x", "x.", "a..b"])
def test_a_section_name_that_is_no_plain_name_is_an_unknown_section(name):
    # GIVEN a quoted section name with dots WHEN loaded THEN a ConfigError naming it (it was
    # a ModuleNotFoundError traceback: the name went into an import)
    with pytest.raises(c.ConfigError, match=rf"unknown section \[{name}\]"):
        c.load(text=f'["{name}"]\nx = 1\n')


def test_with_values_refuses_a_section_that_is_no_table():
    with pytest.raises(c.ConfigError, match=r"override: \[vehicle\] must be a table"):
        c.defaults().with_values({"vehicle": 5})


def test_every_program_describes_every_section_of_the_shared_file():
    # GIVEN one file for astro-run and astro-vehicle WHEN described THEN [station] is in it too
    # (astro-vehicle's --print-config had left it out), and the hints know it
    assert "[station]" in c.describe().splitlines()
    with pytest.raises(c.ConfigError, match=r"did you mean \[station\]"):
        c.load(text="[statoin]\nx = 1\n")


@pytest.mark.parametrize("text, message", [
    ("[vehicle]\nperiod = 1" + "0" * 400 + "\n",
     "<text>: vehicle.period = 1" + "0" * 19 + "… is outside 0.004..10.0 (s)"),
    ("[vehicle]\nperiod = -1" + "0" * 400 + "\n",
     "<text>: vehicle.period = -" + "1" + "0" * 18 + "… is outside 0.004..10.0 (s)"),
])
def test_an_integer_beyond_any_float_is_a_range_error_with_the_value_cut(text, message):
    # GIVEN a float key set to an integer too large to convert to a float (401 digits)
    # WHEN loaded THEN a ConfigError naming the key and its range, the value cut to 20 digits
    with pytest.raises(c.ConfigError) as e:
        c.load(text=text)
    assert str(e.value) == message


def test_a_file_starting_with_a_byte_order_mark_loads(tmp_path):
    # GIVEN a TOML file saved by Windows Notepad (UTF-8 with a byte-order mark)
    f = tmp_path / "astro.toml"
    f.write_bytes(b"\xef\xbb\xbf[vehicle]\nperiod = 0.5\n")
    # WHEN loaded THEN the mark is ignored
    assert c.load(f).vehicle.period == 0.5


@pytest.mark.parametrize("toml_text, shown", [
    ('[vehicle]\n"per\\niod" = 1\n', "unknown key vehicle.'per\\niod'"),
    ('["veh\\nicle"]\nperiod = 1\n', "unknown section ['veh\\nicle']"),
    ('[vehicle]\n"' + "k" * 300 + '" = 1\n', "unknown key vehicle.'kkkk"),
])
def test_a_name_with_a_newline_or_too_long_is_shown_escaped_on_one_line(tmp_path, toml_text,
                                                                        shown):
    # GIVEN a file whose key or section name holds a newline, or is 300 characters long
    f = tmp_path / "a.toml"
    f.write_text(toml_text)
    # WHEN loaded  THEN the error is one line, the name escaped as a value is, and shortened
    with pytest.raises(c.ConfigError) as e:
        c.load(str(f))
    msg = str(e.value)
    assert "\n" not in msg and shown in msg
    assert len(msg) < 400


def test_a_plain_unknown_name_is_shown_as_it_is(tmp_path):
    f = tmp_path / "a.toml"
    f.write_text("[vehicle]\nperod = 1\n")
    with pytest.raises(c.ConfigError, match=r"unknown key vehicle\.perod \("):
        c.load(str(f))
