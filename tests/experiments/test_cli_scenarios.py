"""`astro-experiments --scenarios FILE`: a user's programme, in the built-in file's schema,
flown instead of the thesis's; its errors named by file and key before anything is made or
flown; its report naming the file and its hash, judging only the thesis's own runs; and the
schema as docs/scenarios.md documents it, with its example loaded and flown."""

import hashlib
import re
from pathlib import Path

import pytest

from astro.experiments import cli, judge, report, scenarios as sc
from astro.toml_compat import tomllib

DOC = Path(__file__).resolve().parents[2] / "docs" / "scenarios.md"

SMALL = """\
[defaults]
cycle_s = 0.40
pre_roll_s = 4.0
record_s = 12.0
desired_before = [0, 0]
panel = ["power", "p", "d", "integral", "depth", "hc_off"]
p = [8, 8, 8]
d = [8, 8, 10]
i = [6, 7]
depth = [40, 40, 40]
start_depth_ft = 6.0

[[scenario]]
name = "mine_a"
group = "step"
figure = "own A"
title = "my step A"
desired = [20, 0]

[[scenario]]
name = "mine_b"
group = "regulation"
figure = "own B"
title = "my regulation B"
desired = [0, 10]
desired_before = [0, 10]
"""


def _doc_example() -> str:
    """The TOML of docs/scenarios.md's complete example (the block after its marker)."""
    m = re.search(r"<!-- example: my_programme.toml -->\n```toml\n(.*?)```", DOC.read_text(
        encoding="utf-8"), re.S)
    assert m, "docs/scenarios.md lost its marked example"
    return m.group(1)


def _write(tmp_path, text, name="mine.toml") -> Path:
    f = tmp_path / name
    f.write_text(text, encoding="utf-8")
    return f


def _err_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


# ---- the user's file replaces the built-in one --------------------------------------

def test_list_shows_the_file_s_names_not_the_thesis_s(tmp_path, capsys):
    # GIVEN a user's programme of two scenarios
    f = _write(tmp_path, SMALL)
    # WHEN listed with --scenarios
    assert cli.main(["--scenarios", str(f), "--list"]) == 0
    # THEN exactly its names are listed, none of the thesis programme's
    assert capsys.readouterr().out.splitlines() == ["mine_a", "mine_b"]


def test_the_file_s_runs_are_flown_instead_of_the_thesis_s(fake_core, tmp_path, capsys):
    # GIVEN a user's programme
    f = _write(tmp_path, SMALL)
    out = tmp_path / "rep"
    # WHEN flown
    assert cli.main(["--scenarios", str(f), "--out", str(out), "--defaults"]) == 0
    # THEN the report has its runs' sections and figures, and no thesis run's
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "`mine_a`: 12 s recorded after 4 s of pre-roll; desired (20°, 0°)" in text
    assert "### my regulation B (own B)" in text
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["mine_a.png", "mine_b.png"]
    assert "roll_step" not in text.split("## Runs")[1]
    # AND a thesis run is no scenario of this programme
    capsys.readouterr()
    assert cli.main(["--scenarios", str(f), "--out", str(tmp_path / "r2"),
                     "--scenario", "roll_step"]) == 2
    assert "unknown scenario 'roll_step' (see --list)" in _err_line(capsys)
    assert not (tmp_path / "r2").exists()


def test_scenario_seed_and_force_work_with_the_file(fake_core, tmp_path):
    # GIVEN a user's programme and a report of it
    f = _write(tmp_path, SMALL)
    out = tmp_path / "rep"
    assert cli.main(["--scenarios", str(f), "--out", str(out), "--defaults"]) == 0
    # WHEN one of its runs is flown again there with another seed, with --force
    assert cli.main(["--scenarios", str(f), "--out", str(out), "--defaults", "--force",
                     "--scenario", "mine_b", "--seed", "7"]) == 0
    # THEN the report is that selection on that seed, and mine_a's figure (the replaced
    # report's, not this one's) is gone
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "plant seed 7" in text and "`mine_b`" in text and "`mine_a`" not in text
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["mine_b.png"]


def test_a_user_report_over_a_thesis_report_removes_the_thesis_figures(fake_core, tmp_path):
    # GIVEN a report of the thesis programme's roll_step in --out
    out = tmp_path / "rep"
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 0
    # WHEN a user's programme replaces it with --force
    f = _write(tmp_path, SMALL)
    assert cli.main(["--scenarios", str(f), "--out", str(out), "--defaults", "--force"]) == 0
    # THEN the thesis figure is removed (it would pass for this run's), and so named
    assert not (out / "figures" / "roll_step.png").exists()
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "were removed: `roll_step.png`." in text and "were kept" not in text


# ---- errors name the file and the key, before anything is made or flown --------------

@pytest.mark.parametrize("edit, says", [
    (lambda t: t.replace("record_s = 12.0", "record_s = 0.5"),
     "record_s = 0.5 must be a number in 1.0..3600.0"),
    (lambda t: t.replace('desired = [0, 10]', 'desired = [0, 100]'),
     "scenario 'mine_b': desired[1] = 100 (pitch) must be in -90..90"),
    (lambda t: t.replace('title = "my step A"', 'title = "my step A"\ncylce_s = 0.2'),
     "scenario 'mine_a': unknown key(s) ['cylce_s']"),
    (lambda t: t.replace('title = "my step A"', 'title = "my step A"\nsweep = "x"'),
     "scenario 'mine_a': unknown key(s) ['sweep']"),  # was accepted and ignored
    (lambda t: t.replace('figure = "own A"', 'figure = 5'),
     "scenario 'mine_a': figure must be a non-empty string, got 5"),
    (lambda t: t + '[[sweep]]\nname = "sw"\nbase = "nope"\nfigure = "f"\ntitle = "t"\n'
                   'gain = "p"\nvalues = [5]\n', "sweep 'sw': base = 'nope' is not a scenario"),
    (lambda t: t.split("[[scenario]]")[0], "no [[scenario]]: a programme needs at least one run"),
    (lambda t: t.replace("[defaults]", "[default]"),
     "unknown top-level table(s) or key(s) [default] (did you mean [defaults]?)"),
])
def test_an_error_in_the_file_names_file_and_key_exit_2_nothing_made(
        fake_core, tmp_path, capsys, edit, says):
    # GIVEN a user's programme with one mistake
    f = _write(tmp_path, edit(SMALL))
    out = tmp_path / "rep"
    # WHEN it is to be flown (or listed)
    assert cli.main(["--scenarios", str(f), "--out", str(out)]) == 2
    # THEN one line names the file and the entry/key, and --out was not made
    err = _err_line(capsys)
    assert err.startswith(f"astro-experiments: error: {f}: ") and says in err, err
    assert not out.exists()
    assert cli.main(["--scenarios", str(f), "--list"]) == 2
    assert says in _err_line(capsys)


@pytest.mark.parametrize("make, says", [
    (lambda d: d / "missing.toml", "missing.toml: no such scenario file"),
    (lambda d: d, "cannot read it: Is a directory"),
    (lambda d: (d / "latin.toml").write_bytes(b"[defaults]\n# caf\xe9\n") and d / "latin.toml",
     "latin.toml: not UTF-8 text (byte 16 is 0xe9), so not a TOML scenario file"),
    (lambda d: (d / "bad.toml").write_text("a = 1\nb == 2\n") and d / "bad.toml",
     "bad.toml: not valid TOML: Invalid value (at line 2, column 4)"),
])
def test_a_file_that_cannot_be_read_as_toml_is_one_line_exit_2(fake_core, tmp_path, capsys,
                                                                make, says):
    # GIVEN a --scenarios that is missing, a directory, not UTF-8 or not TOML
    f = make(tmp_path)
    out = tmp_path / "rep"
    # WHEN flown THEN one line says which and where, exit 2, no --out
    assert cli.main(["--scenarios", str(f), "--out", str(out)]) == 2
    assert says in _err_line(capsys)
    assert not out.exists()


def test_an_empty_scenarios_is_no_file(fake_core, tmp_path, capsys):
    # GIVEN --scenarios '' (no file named: not "the built-in programme", not ".")
    # WHEN flown THEN it is refused as such
    assert cli.main(["--scenarios", "", "--out", str(tmp_path / "rep")]) == 2
    assert "--scenarios must name a TOML file, got ''" in _err_line(capsys)
    assert not (tmp_path / "rep").exists()


@pytest.mark.parametrize("key, says", [
    ("start_x = 15.0", "start_x = 15 m puts the hull in the end wall"),
    ("start_depth_ft = 30.0", "depth = 30 ft is outside the pool"),
])
def test_a_run_the_plant_cannot_start_is_refused_before_anything_is_flown(
        tmp_path, capsys, monkeypatch, key, says):
    # GIVEN a user's run placed in the end wall or through the bottom of the real plant's pool
    pytest.importorskip("astro_core")
    from astro.experiments import run

    f = _write(tmp_path, SMALL.replace('desired = [0, 10]\n', f'desired = [0, 10]\n{key}\n'))
    flown = []
    monkeypatch.setattr(run, "simulate", lambda scn, **kw: flown.append(scn.name))
    out = tmp_path / "rep"
    # WHEN flown
    assert cli.main(["--scenarios", str(f), "--out", str(out), "--defaults"]) == 2
    # THEN one line names the file, the run and what is wrong, before any run or --out
    err = _err_line(capsys)
    assert f"{f}: scenario 'mine_b': " in err and says in err, err
    assert flown == [] and not out.exists()


# ---- the report names the file and its hash, and claims nothing of the thesis's -------

def test_the_report_names_the_file_and_its_hash(fake_core, tmp_path):
    # GIVEN a user's programme
    f = _write(tmp_path, SMALL)
    sha = hashlib.sha256(f.read_bytes()).hexdigest()[:12]
    builtin = hashlib.sha256(sc.DEFAULT_FILE.read_bytes()).hexdigest()[:12]
    out = tmp_path / "rep"
    # WHEN flown
    assert cli.main(["--scenarios", str(f), "--out", str(out), "--defaults"]) == 0
    lines = (out / "report.md").read_text(encoding="utf-8").splitlines()
    # THEN its title says it is not the thesis programme, and a line names file and hash
    assert lines[0] == "# ASTRO test programme mine.toml, simulated (not the thesis programme)"
    assert report.is_ours("\n".join(lines))
    line = next(ln for ln in lines if ln.startswith("Programme: "))
    assert f"`{f.resolve()}` (sha256 {sha})" in line and "**not** the thesis programme" in line
    assert f"sha256 {builtin}" in line
    # AND the thesis programme's report names the built-in file and its hash
    out2 = tmp_path / "rep2"
    assert cli.main(["--out", str(out2), "--scenario", "roll_step", "--defaults"]) == 0
    text = (out2 / "report.md").read_text(encoding="utf-8")
    assert text.startswith(report.TITLE + "\n")
    assert f"Programme: the thesis programme, `{sc.DEFAULT_FILE}` (sha256 {builtin})." in text


def test_a_thesis_name_defined_otherwise_is_not_judged_nor_given_the_thesis_figure(
        fake_core, tmp_path, capsys):
    # GIVEN a user's file with a run named roll_step that is a 30° step, labelled its own way
    raw = tomllib.loads(sc.DEFAULT_FILE.read_text(encoding="utf-8"))
    thesis_step = next(s for s in raw["scenario"] if s["name"] == "roll_step")
    f = _write(tmp_path, SMALL + '\n[[scenario]]\nname = "roll_step"\ngroup = "step"\n'
                                 'figure = "own: 30° step"\ntitle = "my 30° step"\n'
                                 'desired = [30, 0]\nrecord_s = 90.0\npre_roll_s = 30.0\n')
    out = tmp_path / "rep"
    # WHEN flown
    assert cli.main(["--scenarios", str(f), "--out", str(out), "--defaults"]) == 0
    printed = capsys.readouterr().out
    text = (out / "report.md").read_text(encoding="utf-8")
    # THEN roll_step's SPEC §5 targets are not judged: its definition is not the thesis's
    assert "roll_step_settle  " in printed and "not judged: needs roll_step" in printed
    assert "| 45° roll step, final gains: settle |" not in text
    assert "0 of 0 targets in band" in printed
    assert "not defined as in the thesis programme" in printed
    # AND its section claims no thesis figure (Fig. 5.2.2 is the thesis's roll_step's)
    assert "### my 30° step (own: 30° step)" in text and "Fig. 5.2.2" not in text
    assert thesis_step["figure"] == "5.2.2"


def test_a_thesis_run_copied_unchanged_is_judged(fake_core, tmp_path, capsys):
    # GIVEN a user's file that takes the thesis's [defaults] and roll_step unchanged but
    # for its title (a label), beside a run of its own
    raw = sc.DEFAULT_FILE.read_text(encoding="utf-8")
    defaults = raw[raw.index("[defaults]"):raw.index("[[scenario]]")]
    step = raw[raw.index('[[scenario]]\nname = "roll_step"'):
               raw.index('[[scenario]]\nname = "pitch_step"')]
    f = _write(tmp_path, defaults + step.replace(
        'title = "Orientation angle response to a 45° roll step input"', 'title = "retitled"')
        + SMALL[SMALL.index("[[scenario]]"):])
    out = tmp_path / "rep"
    # WHEN flown
    assert cli.main(["--scenarios", str(f), "--out", str(out), "--defaults"]) == 0
    printed = capsys.readouterr().out
    # THEN the targets of roll_step are judged, as on the thesis programme; no other is
    judged = {t.key for t in judge.TARGETS if all(n == "roll_step" for n in t.runs)}
    assert judged == {"roll_step_settle", "roll_step_overshoot"}
    assert f"of 2 targets in band; {len(judge.TARGETS) - 2} not judged" in printed
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "| 45° roll step, final gains: settle | 5.2.2 |" in text


# ---- the documented schema and its example ------------------------------------------

def test_every_key_of_the_schema_is_documented():
    # GIVEN the documentation of --scenarios FILE
    text = DOC.read_text(encoding="utf-8")
    section = text  # docs/scenarios.md is that documentation, whole
    # THEN every key, table, panel switch and group the loader accepts is named in it
    keys = (sc._SCENARIO_KEYS | sc._SWEEP_KEYS | sc._EVENT_KEYS | sc._HOLD_KEYS
            | {"levels_per_deg", "levels_per_dps", "max_levels"} | set(sc.PANEL_BITS)
            | set(sc.GROUPS))
    missing = sorted(k for k in keys if f"`{k}`" not in section)
    assert missing == []
    for table in ("`[defaults]`", "`[[scenario]]`", "`[[sweep]]`"):
        assert table in section
    # AND the keys it calls "default required" are those the loader requires
    rows = [ln for ln in section.splitlines() if ln.startswith("| `")
            and "*default required*" in ln]
    named = {k for ln in rows for k in re.findall(r"^\| `([a-z_]+)`(?:, `([a-z_]+)`)?", ln)[0] if k}
    assert named == set(sc._REQUIRED_DEFAULTS)


def test_the_documented_example_loads(tmp_path):
    # GIVEN the complete example of docs/scenarios.md, saved as a file
    f = _write(tmp_path, _doc_example(), "my_programme.toml")
    # WHEN loaded by the loader --scenarios uses
    prog = sc.load(f)
    # THEN it is the programme the doc describes: two scenarios and a P sweep of two
    assert [s.name for s in prog.all_runs()] == ["roll_step_30", "pitch_push_20",
                                                 "p_sweep_30_6", "p_sweep_30_10"]
    assert all(s.record_s == 30.0 for s in prog.all_runs())
    assert prog.get("pitch_push_20").events[0].torque_nm == (0.0, 20.0, 0.0)
    assert prog.source == f and prog.sha256 == hashlib.sha256(f.read_bytes()).hexdigest()


def test_the_documented_example_flies_on_the_plant(tmp_path, capsys):
    # GIVEN the documented example and astro_core's own plant (not the toy one)
    pytest.importorskip("astro_core")
    f = _write(tmp_path, _doc_example(), "my_programme.toml")
    out = tmp_path / "rep"
    # WHEN flown as the doc says
    assert cli.main(["--scenarios", str(f), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    # THEN every run of it is in the report, with the sweeps figure, and it judges no
    # SPEC §5 target (none of its runs is a thesis run), as the doc says
    text = (out / "report.md").read_text(encoding="utf-8")
    for name in ("roll_step_30", "pitch_push_20"):
        assert f"`{name}`: 30 s recorded after 10 s of pre-roll" in text
    assert "## Gain sweeps (own: P sweep)" in text
    assert sorted(p.name for p in (out / "figures").iterdir()) == [
        "pitch_push_20.png", "roll_step_30.png", "sweeps.png"]
    assert f"0 of 0 targets in band; {len(judge.TARGETS)} not judged" in printed
    assert f"0 of 0 targets in band; {len(judge.TARGETS)} not judged" in \
        DOC.read_text(encoding="utf-8").replace("\n", " ")


def test_an_own_figure_label_is_not_shown_as_a_thesis_figure():
    # GIVEN figure labels: a thesis number, a section, a user's own text
    # THEN only the number is shown as "Fig."
    assert sc.figure_label("5.2.2") == "Fig. 5.2.2"
    assert sc.figure_label("§5.1") == "§5.1"
    assert sc.figure_label("own: 30° step") == "own: 30° step"
