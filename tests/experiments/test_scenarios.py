"""The scenario file: every SPEC §6 test is there, as the thesis ran it, and bad entries
are rejected with a message naming the entry and the key."""

import copy
import tomllib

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
    assert rs.panel == 0xEC
    pd = prog.get("pd_roll_step")
    assert (pd.p, pd.d) == ((9, 9, 9), (7, 7, 7))
    assert pd.panel == 0xE0 and not pd.depth_hold  # PD only, no depth control yet (§5.1)
    assert pd.record_s == 45.0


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
    (lambda d: d["scenario"][0].update(thc=[[0, 128, 128, 300]]), "thc[0][1:][2] = 300"),
    (lambda d: d["scenario"].append(dict(d["scenario"][0])), "defined twice"),
    (lambda d: d["sweep"][0].update(base="nothing"), "is not a scenario"),
    (lambda d: d["sweep"][0].update(gain="k"), "gain = 'k'"),
])
def test_bad_entries_name_what_is_wrong(mutate, msg):
    with pytest.raises(sc.ScenarioError) as exc:
        sc.from_dict(_with(mutate))
    assert msg in str(exc.value)
    assert "scenario" in str(exc.value) or "sweep" in str(exc.value)


def test_invalid_toml_is_a_scenario_error(tmp_path):
    bad = tmp_path / "s.toml"
    bad.write_text("[[scenario]\nname=", encoding="utf-8")
    with pytest.raises(sc.ScenarioError, match="not valid TOML"):
        sc.load(bad)
