"""The scenario file: every SPEC §6 test is there, as the thesis ran it, and bad entries
are rejected with a message naming the entry and the key."""

import copy
from astro.toml_compat import tomllib

import pytest

from astro.experiments import scenarios as sc
from astro.experiments.targets import TARGETS, runs_needed

RAW = tomllib.loads(sc.DEFAULT_FILE.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def prog():
    return sc.load()


def test_programme_covers_spec_section_6(prog):
    groups = {s.group for s in prog.scenarios}
    assert groups == set(sc.GROUPS)
    reg = {s.desired for s in prog.scenarios if s.group == "regulation"}
    assert reg == {(0, 0), (45, 0), (0, 45)}
    steps = {s.desired for s in prog.scenarios if s.group == "step"}
    assert steps == {(45, 0), (0, 45)}
    depth = {s.desired for s in prog.scenarios if s.group == "depth"}
    assert depth == {(0, 0), (45, 0), (0, 45)}
    ff = [s for s in prog.scenarios if s.group == "free_flight"]
    assert len(ff) == 2 and all(s.yaw_correction is not None and s.desired == (0, 0) for s in ff)
    assert {sw.gain for sw in prog.sweeps} == {"p", "d", "i"}
    for sw in prog.sweeps:
        assert sw.values == tuple(range(5, 13))  # §5.1/§5.2: "5 to 12"


def test_every_run_follows_the_thesis_protocol(prog):
    for s in prog.all_runs():
        assert s.cycle_s == 0.40  # §4.0 cycle
        assert s.figure  # every test has its thesis figure
        if s.group in ("step", "pd", "integral"):
            assert s.desired_before == (0, 0) and 45 in s.desired  # step at take-data
        if s.group == "disturbance":
            assert s.events and all(e.t_s == 45.0 for e in s.events)  # 45 s settling
            assert s.record_s >= 45 + 60  # then 60-90 s to return
        if s.group == "depth":
            downs = [e for e in s.events if e.force_n[2] < 0]
            ups = [e for e in s.events if e.force_n[2] > 0]
            assert len(downs) == len(ups) == 1 and all(e.frame == "pool" for e in s.events)
            assert ups[0].t_s - downs[0].t_s >= 60 and s.record_s - ups[0].t_s >= 60
        if s.group == "error_analysis":
            assert not s.powered and s.hold is not None and s.hold.at == "bottom"


def test_final_gains_are_table_5_2_1_and_pd_runs_are_p9_d7(prog):
    rs = prog.get("roll_step")
    assert (rs.p, rs.d, rs.i, rs.depth) == ((8, 8, 8), (8, 8, 10), (6, 7), (40, 40, 40))
    assert rs.panel == 0xEE  # power, P, D, depth, integral, hand controllers off (§4.0)
    pd = prog.get("pd_roll_step")
    assert (pd.p, pd.d) == ((9, 9, 9), (7, 7, 7))
    assert pd.panel == 0xE2 and not pd.depth_hold  # PD only, no depth control yet (§5.1)
    assert pd.record_s == 45.0


def test_hand_controllers_are_off_except_in_free_flight(prog):
    # §4.0: "The regular hand controller commands were disabled for the bulk of the
    # experiments"; free flight (§5.2) is flown on them
    hc_off = sc.PANEL_BITS["hc_off"]
    for s in prog.all_runs():
        if s.group == "free_flight":
            assert not s.panel & hc_off and s.thc, s.name
        else:
            assert s.panel & hc_off and not s.thc, s.name


def test_free_flight_starts_clear_of_the_end_walls(prog):
    x = prog.get("x_translation")
    assert x.start_x <= -9.0  # near the aft end: forward 40 s, back 40 s (Fig. 5.2.10)
    y = prog.get("y_translation")
    assert y.start_yaw == 90.0 and y.start_x == 0.0


def test_figure_labels_follow_the_gains_of_the_thesis_figure(prog):
    # GIVEN the thesis's figures and the gains they were flown with
    assert prog.get("pd_roll_step").figure == "5.1.1a"
    assert prog.get("pd_roll_step").error_figure == "5.1.2a"
    assert prog.get("pd_pitch_step").error_figure == "5.1.2b"
    assert prog.get("pd_roll_step_final_pd").figure == "§5.1"  # Fig. 5.1.1 is P 9 D 7
    for n in ("power_off_0_0", "power_off_45_0", "power_off_0_45"):
        s = prog.get(n)
        assert (s.figure, s.sensor_figure) == ("5.4.2", "5.4.1, 5.4.3-5.4.5")
    # THEN a sweep member has the thesis figure only when it has its base's (the figure's)
    # gains; the rest are labelled with the section
    expect = {"pd_sweep_p": (9, "5.1.1a", "§5.1"), "pd_sweep_d": (7, "5.1.1a", "§5.1"),
              "integral_sweep_roll": (6, "5.2.1a", "§5.2"),
              "integral_sweep_pitch": (11, "5.2.1b", "§5.2")}
    for sw in prog.sweeps:
        at, fig, section = expect[sw.name]
        for m in sw.members:
            if m.sweep_value == at:
                assert m.figure == fig, m.name
            else:
                assert m.figure == section and m.error_figure is None, m.name
    assert sc.figure_label("5.2.2") == "Fig. 5.2.2" and sc.figure_label("§5.1") == "§5.1"


def test_sweep_members_change_only_their_gain(prog):
    sw = next(s for s in prog.sweeps if s.name == "pd_sweep_d")
    base = prog.get(sw.base)
    for m, v in zip(sw.members, sw.values):
        assert m.d == (v, v, v) and m.p == base.p and m.i == base.i
        assert m.sweep == "pd_sweep_d" and m.sweep_value == v


def test_targets_name_only_runs_that_exist(prog):
    names = {s.name for s in prog.all_runs()}
    assert set(runs_needed()) <= names
    assert len({t.key for t in TARGETS}) == len(TARGETS)


def _with(mutate):
    doc = copy.deepcopy(RAW)
    mutate(doc)
    return doc


@pytest.mark.parametrize("mutate, msg", [
    (lambda d: d["scenario"][0].update(p=[8, 8]), "p must be a list of 3"),
    (lambda d: d["scenario"][0].update(d=[8, 8, 300]), "d[2] = 300"),
    (lambda d: d["scenario"][0].update(desired=[0, 95]), "pitch"),
    (lambda d: d["scenario"][0].update(panel=["power", "warp"]), "'warp' unknown"),
    (lambda d: d["scenario"][0].update(group="party"), "group = 'party'"),
    (lambda d: d["scenario"][0].update(colour="red"), "unknown key(s) ['colour']"),
    (lambda d: d["scenario"][0].pop("figure"), "missing key 'figure'"),
    (lambda d: d["scenario"][0].update(record_s=-3), "record_s"),
    (lambda d: d["scenario"][0].update(events=[{"t_s": 1, "kind": "kick", "duration_s": 1}]),
     "only 'push'"),
    (lambda d: d["scenario"][0].update(
        events=[{"t_s": 500, "kind": "push", "duration_s": 1, "torque_nm": [1, 0, 0]}]), "t_s = 500"),
    (lambda d: d["scenario"][0].update(
        events=[{"t_s": 5, "kind": "push", "duration_s": 1}]), "non-zero force_n or torque_nm"),
    (lambda d: d["scenario"][0].update(thc=[[0, 128, 128, 300]]), "thc[0][3] = 300"),
    (lambda d: d["scenario"].append(dict(d["scenario"][0])), "defined twice"),
    (lambda d: d["sweep"][0].update(base="nothing"), "is not a scenario"),
    (lambda d: d["sweep"][0].update(gain="k"), "gain = 'k'"),
    # wrong types name the entry and what was expected, never an AttributeError/TypeError
    (lambda d: d["scenario"][0].update(hold=5), "hold must be a table"),
    (lambda d: d["scenario"][0].update(hold={"roll": 0, "pitch": 0, "yaw": 3}),
     "hold: unknown key(s) ['yaw']"),
    (lambda d: d["scenario"][0].update(start_attitude=5), "start_attitude must be [roll, pitch]"),
    (lambda d: d["scenario"][0].update(start_attitude=[1, 2, 3]),
     "start_attitude must be [roll, pitch]"),
    (lambda d: d["scenario"][0].update(events=5), "events must be a list of push tables, got 5"),
    (lambda d: d["scenario"][0].update(events=[5]), "events[0]: must be a push table"),
    (lambda d: d["scenario"][0].update(thc=5), "thc must be a list of [t_s, x, y, z] rows, got 5"),
    (lambda d: d["scenario"][0].update(thc=[5]), "thc[0] must be [t_s, x, y, z]"),
    (lambda d: d["scenario"][0].update(start_x=40.0), "start_x = 40.0 must be a number"),
    (lambda d: d["scenario"][0].update(depth_figure=5), "depth_figure must be a non-empty string"),
    (lambda d: d["sweep"][0].update(values=5), "values must be a list of integers, got 5"),
    (lambda d: d["sweep"][0].update(values=[]), "values must be a list of integers, got []"),
    (lambda d: d["sweep"][0].update(values=[5, "x"]), "values[1] = 'x'"),
    (lambda d: d["sweep"][0].update(step=2), "unknown key(s) ['step']"),
    (lambda d: d["sweep"][0].update(base=[1]), "base = [1] is not a scenario"),
    (lambda d: d.update(scenario=5), "scenario must be an array of tables"),
    (lambda d: d.update(sweep=[5]), "[[sweep]] entry must be a table"),
])
def test_bad_entries_name_what_is_wrong(mutate, msg):
    with pytest.raises(sc.ScenarioError) as exc:
        sc.from_dict(_with(mutate))
    assert msg in str(exc.value)
    assert "scenario" in str(exc.value) or "sweep" in str(exc.value)


@pytest.mark.parametrize("table", ["scenario", "sweep"])
@pytest.mark.parametrize("name", [["a"], 5, "", "../evil", "a/b", ".hidden", "a b", "x" * 65,
                                  "é", "-lead"])
def test_a_name_that_is_no_safe_file_name_is_refused(table, name):
    # GIVEN the committed file with one scenario's or sweep's name not a safe file name
    # (it becomes figures/NAME.png, and a sweep's NAME_VALUE is a member's)
    # WHEN it is loaded
    # THEN a ScenarioError names the entry, the form a name must have and the value
    with pytest.raises(sc.ScenarioError) as exc:
        sc.from_dict(_with(lambda d: d[table][0].update(name=name)))
    msg = str(exc.value)
    assert f"{table} " in msg and "name must be a letter or digit, then letters, digits, " \
        "'_' or '-' (at most 64 characters)" in msg and f"got {name!r}" in msg


@pytest.mark.parametrize("name", ["a", "Run-2", "x" * 64, "0_start"])
def test_a_safe_name_is_accepted_and_planned_under_figures(name):
    # GIVEN a scenario renamed to a safe file name WHEN loaded THEN its figure is NAME.png
    from astro.experiments import report

    prog = sc.from_dict(_with(lambda d: d["scenario"][0].update(name=name)))
    assert f"figures/{name}.png" in report.planned_files(prog, [name])


def test_invalid_toml_is_a_scenario_error(tmp_path):
    bad = tmp_path / "s.toml"
    bad.write_text("[[scenario]\nname=", encoding="utf-8")
    with pytest.raises(sc.ScenarioError, match="not valid TOML"):
        sc.load(bad)


@pytest.mark.parametrize("key", ["cycle_s", "pre_roll_s", "record_s", "desired_before", "panel",
                                 "p", "d", "i", "depth", "start_depth_ft"])
def test_a_default_missing_from_defaults_is_named(key):
    # GIVEN the committed file with one [defaults] key taken out
    doc = _with(lambda d: d["defaults"].pop(key))
    # WHEN it is loaded
    # THEN a ScenarioError names [defaults] and the key (not a bare KeyError)
    with pytest.raises(sc.ScenarioError) as exc:
        sc.from_dict(doc)
    assert f"[defaults]: missing key(s) {key!r}" in str(exc.value)


@pytest.mark.parametrize("mutate, msg", [
    # a misspelt default is unknown, with the key it was meant to be
    (lambda d: d["defaults"].update(cylce_s=d["defaults"].pop("cycle_s")),
     "[defaults]: unknown key(s) 'cylce_s' (did you mean 'cycle_s'?)"),
    (lambda d: d["defaults"].update(foo=1), "[defaults]: unknown key(s) 'foo'"),
    (lambda d: d["defaults"].update(name="x"), "[defaults]: unknown key(s) 'name'"),
    # a misspelt array of tables or table is refused, not loaded as nothing
    (lambda d: d.update(sweeps=d.pop("sweep")),
     "unknown top-level table(s) or key(s) [[sweeps]] (did you mean [[sweep]]?)"),
    (lambda d: d.update(default=d.pop("defaults")),
     "unknown top-level table(s) or key(s) [default] (did you mean [defaults]?)"),
    (lambda d: d.update(colour="red"), "unknown top-level table(s) or key(s) colour"),
])
def test_unknown_defaults_and_top_level_names_are_refused(mutate, msg):
    # GIVEN the committed file with a misspelt or unknown name in [defaults] or at the top
    # WHEN it is loaded
    # THEN a ScenarioError names it (and the near miss when there is one)
    with pytest.raises(sc.ScenarioError) as exc:
        sc.from_dict(_with(mutate))
    assert msg in str(exc.value)


def test_a_default_may_be_given_as_any_scenario_key():
    # GIVEN [defaults] that also sets an optional scenario key (a start heading)
    prog = sc.from_dict(_with(lambda d: d["defaults"].update(start_yaw=10.0)))
    # THEN it loads and the scenarios that do not set it take it
    assert all(s.start_yaw == 10.0 for s in prog.scenarios
               if "start_yaw" not in next(r for r in RAW["scenario"] if r["name"] == s.name))
