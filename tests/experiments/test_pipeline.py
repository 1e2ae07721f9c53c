"""The run protocol, report and CLI, exercised on the toy plant of conftest.py.

These check plumbing (what is recorded when, what the files say, how errors surface), not
the simulator's physics — that is test_thesis_profile.py, on astro_core's own plant."""

import errno
import math
import os
import signal
import time

import numpy as np
import pytest

from astro.experiments import backend, cli, figures, judge, report, run, scenarios
from astro.reference.mixer import strip


@pytest.fixture(scope="module")
def prog():
    return scenarios.load()


def test_hc_byte_is_the_inverse_of_jetselect_strip():
    for level in range(-15, 16):
        assert strip(backend.hc_byte(level)) == level


def test_pool_yaw_rate_projects_body_rates_on_the_vertical():
    assert backend.pool_yaw_rate(0, 0, (3, 4, 5)) == pytest.approx(5)
    assert backend.pool_yaw_rate(90, 0, (3, 4, 5)) == pytest.approx(4)  # roll 90: body y up
    assert backend.pool_yaw_rate(0, 90, (3, 4, 5)) == pytest.approx(-3)  # nose down: -x up


def test_step_is_applied_when_data_taking_starts(fake_core, prog):
    scn = prog.get("roll_step")
    tr = run.simulate(scn, seed=3)
    assert len(tr.t) == scn.n_cycles == 225 and tr.t[0] == 0.0
    assert tr.t[1] - tr.t[0] == pytest.approx(0.40)
    assert abs(tr.roll[0]) < 1.0  # still at (0,0) on the first recorded cycle
    assert tr.roll[-1] == pytest.approx(45.0, abs=2.0)  # the toy plant follows the step
    assert tr.desired == (45.0, 0.0)
    assert math.isfinite(tr.hold_counts)  # depth hold captured before data taking


def test_power_off_run_never_fires_a_thruster(fake_core, prog):
    tr = run.simulate(prog.get("power_off_45_0"), seed=1)
    assert not np.any(tr.motors)
    assert np.median(tr.roll) == pytest.approx(45.0, abs=2.0)  # held at its attitude


def test_disturbance_push_lands_after_45_s(fake_core, prog):
    tr = run.simulate(prog.get("roll_disturbance"), seed=1)
    before = np.abs(tr.err_roll[tr.t < 45.0]).max()
    after = np.abs(tr.err_roll[(tr.t > 45.0) & (tr.t < 50.0)]).max()
    assert before < 5.0 and after > 10.0  # one gauge count is ~1.6° of roll
    assert tr.releases == (46.0,)


def test_run_seeds_differ_per_run_and_are_stable():
    assert run.run_seed(0, "a") == run.run_seed(0, "a")
    assert run.run_seed(0, "a") != run.run_seed(0, "b")
    assert run.run_seed(0, "a") != run.run_seed(1, "a")


def test_judge_skips_targets_without_their_runs(fake_core, prog):
    runs = run.run_many([prog.get("roll_step")], seed=0)
    keys = [t.key for t, _, _ in judge.judge(runs)]
    assert keys == ["roll_step_settle", "roll_step_overshoot"]


def test_params_file_forms(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('[params]\na = 1.5\nb = { value = 2, source = "fit" }\n', encoding="utf-8")
    assert run.load_params(f) == {"a": 1.5, "b": 2.0}
    f.write_text('[params]\na = "x"\n', encoding="utf-8")
    with pytest.raises(ValueError, match="params.a must be a number"):
        run.load_params(f)
    with pytest.raises(ValueError, match="no such parameter file"):
        run.load_params(tmp_path / "none.toml")


def test_a_params_file_that_is_not_text_or_not_a_file_is_named(tmp_path):
    # GIVEN a latin-1 parameter file and a folder given as one
    f = tmp_path / "p.toml"
    f.write_bytes(b'[params]\na = "\xff"\n')
    # WHEN loaded THEN the error names the file and what is wrong with it
    with pytest.raises(ValueError, match=r"p\.toml: not UTF-8 text \(byte 14 is 0xff\)"):
        run.load_params(f)
    with pytest.raises(ValueError, match=r"cannot read it: Is a directory"):
        run.load_params(tmp_path)


def test_cli_writes_report_and_refuses_to_overwrite(fake_core, tmp_path, capsys):
    out = tmp_path / "rep"
    rc = cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"])
    assert rc == 0
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "| 45° roll step, final gains: settle | 5.2.2 |" in text
    assert "figures/roll_step.png" in text
    assert (out / "figures" / "roll_step.png").read_bytes()[:4] == b"\x89PNG"
    stamp = (out / "report.md").stat().st_mtime_ns
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 2
    err = capsys.readouterr().err
    assert "exists (use --force" in err and "Traceback" not in err
    assert (out / "report.md").stat().st_mtime_ns == stamp
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults", "--force"]) == 0


def test_report_shows_power_off_sensors_and_depth_push_recovery(fake_core, tmp_path):
    # GIVEN a power-off run and a depth-disturbance run
    out = tmp_path / "rep"
    rc = cli.main(["--out", str(out), "--scenario", "power_off_0_0",
                   "--scenario", "depth_disturbance_0_0", "--defaults"])
    assert rc == 0
    text = (out / "report.md").read_text(encoding="utf-8")
    # THEN the power-off run has its raw-sensor figure (Figs. 5.4.1, 5.4.3-5) and noise lines
    assert "figures/power_off_0_0_sensors.png" in text
    assert (out / "figures" / "power_off_0_0_sensors.png").read_bytes()[:4] == b"\x89PNG"
    assert "gauge 4 noise, p99 |x − median| (counts)" in text and "yaw rate noise" in text
    # AND each depth push has its own depth peak and recovery
    assert "push 1: peak |depth error| after release (ft)" in text
    assert "push 2: back within ±0.5 ft (for 10 s) after release (s)" in text
    # AND the power-off PNGs carry their own figure numbers: angles 5.4.2, sensors the rest
    assert "### Sensor noise at rest, power off, (0°,0°) (Fig. 5.4.2, sensors Fig. 5.4.1, " \
           "5.4.3-5.4.5)" in text


def test_report_draws_the_pd_error_angle_and_labels_by_gains(fake_core, tmp_path):
    # GIVEN the PD roll step (Figs. 5.1.1a, 5.1.2a) and the final-gains PD run (no figure)
    out = tmp_path / "rep"
    assert cli.main(["--out", str(out), "--scenario", "pd_roll_step",
                     "--scenario", "pd_roll_step_final_pd", "--defaults"]) == 0
    text = (out / "report.md").read_text(encoding="utf-8")
    # THEN the P 9 D 7 run has its φe figure (Fig. 5.1.2a) beside Fig. 5.1.1a
    assert "(Fig. 5.1.1a, error angle Fig. 5.1.2a)" in text
    assert (out / "figures" / "pd_roll_step_error.png").read_bytes()[:4] == b"\x89PNG"
    assert "error angle φe, mean over the last half (deg)" in text
    # AND the Table 5.2.1 P and D run is labelled with its section, with no φe figure
    assert "Table 5.2.1 P and D (§5.1)" in text
    assert not (out / "figures" / "pd_roll_step_final_pd_error.png").exists()


def test_trajectory_keeps_theta_e_and_stored_gyros(fake_core, prog):
    # GIVEN a PD step flown cycle by cycle WHEN recorded THEN φe is the controller's (deg,
    # ≥ 0, large at the step) and the gyros are the stored ones (zeroed: ≈ 2048 at rest)
    tr = run.simulate(prog.get("pd_roll_step"), seed=0)
    assert tr.theta_e[0] == pytest.approx(45.0, abs=3.0) and np.all(tr.theta_e >= 0)
    rest = run.simulate(prog.get("power_off_0_0"), seed=0)
    assert np.all(np.abs(rest.gyros - 2048) <= 1)
    # AND each axis's rate uses its own station formula (SECSMSGS.C RX_Gyros)
    from astro.station.state import GYRO_FORMULAS
    assert rest.rates_dps[0] == pytest.approx([a + b * g for (a, b), g in
                                               zip(GYRO_FORMULAS, rest.gyros[0])])


def test_progress_is_redrawn_on_a_tty_and_one_line_per_run_in_a_log():
    import io

    class Tty(io.StringIO):
        def isatty(self):
            return True

    log, tty = io.StringIO(), Tty()
    for stream in (log, tty):
        p = cli.Progress(2, stream=stream)
        p("a")
        p("b")
    assert log.getvalue().count("\n") == 2 and "\r" not in log.getvalue()
    assert tty.getvalue().count("\r") == 2 and tty.getvalue().count("\n") == 1


def test_a_sweep_member_runs_alone_and_is_listed(fake_core, tmp_path, capsys):
    # GIVEN one member of the D sweep WHEN listed and run alone THEN it has its own section
    assert cli.main(["--list"]) == 0
    assert "  pd_sweep_d_12" in capsys.readouterr().out.splitlines()
    out = tmp_path / "rep"
    assert cli.main(["--out", str(out), "--scenario", "pd_sweep_d_12", "--defaults"]) == 0
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "`pd_sweep_d_12`" in text and "figures/pd_sweep_d_12.png" in text


@pytest.mark.parametrize("argv, msg", [
    (["--scenario", "roll_step"], "--out DIR is required"),
    (["--out", "X", "--scenario", "nope"], "unknown scenario 'nope'"),
    (["--out", "X", "--profile", "turbo"], "unknown profile 'turbo'"),
    (["--out", "X", "--params", "missing.toml"], "no such parameter file"),
    (["--out", "X", "--params", "a.toml", "--defaults"], "exclude each other"),
    # an empty --params is no file, not "the fitted set" (it was silently ignored)
    (["--out", "X", "--params", ""], "--params must name a TOML file, got ''"),
    (["--out", "X", "--params", "", "--defaults"], "exclude each other"),
])
def test_cli_user_errors_are_one_line_exit_2(fake_core, tmp_path, monkeypatch, capsys, argv, msg):
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "X").exists()  # refused before --out is made


def test_cli_out_under_a_file_or_over_a_report_directory_is_one_line(fake_core, tmp_path, capsys):
    # GIVEN --out below a plain file, --out whose report.md is a directory, and one whose
    # figures is a file
    (tmp_path / "afile").write_text("x")
    (tmp_path / "rd" / "report.md").mkdir(parents=True)
    (tmp_path / "fd").mkdir()
    (tmp_path / "fd" / "figures").write_text("x")
    for argv, msg in ((["--out", str(tmp_path / "afile" / "x")], "afile is a file, not a directory"),
                      (["--out", str(tmp_path / "rd"), "--force"], "report.md is a directory"),
                      (["--out", str(tmp_path / "fd")], "figures is a file, not the figures' folder")):
        # WHEN run THEN one line naming the path, no errno text, exit 2
        assert cli.main([*argv, "--scenario", "roll_step"]) == 2
        err = capsys.readouterr().err
        assert msg in err and "Errno" not in err and err.count("\n") == 1


def test_cli_an_out_that_cannot_be_created_is_refused_before_flying(fake_core, capsys, monkeypatch):
    # GIVEN --out inside /proc/1 (exists, takes no new folders, even for root)
    flown = []
    monkeypatch.setattr(run, "run_many", lambda *a, **k: flown.append(1) or [])
    # WHEN run THEN one line, exit 2, and nothing was flown
    assert cli.main(["--out", "/proc/1/x", "--scenario", "roll_step", "--defaults"]) == 2
    err = capsys.readouterr().err
    assert "--out /proc/1/x: cannot create it" in err and err.count("\n") == 1 and not flown


def test_cli_params_the_plant_refuses_are_refused_before_out_is_made(fake_core, tmp_path,
                                                                     capsys, monkeypatch):
    # GIVEN a parameter file naming a parameter the plant does not have
    flown = []
    monkeypatch.setattr(run, "run_many", lambda *a, **k: flown.append(1) or [])
    params = tmp_path / "p.toml"
    params.write_text("[params]\nno_such_param = 1.0\n", encoding="utf-8")
    out = tmp_path / "rep"
    # WHEN run THEN one line naming it, exit 2, nothing flown and no --out left behind
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--params", str(params)]) == 2
    err = capsys.readouterr().err
    assert "unknown plant parameter 'no_such_param'" in err and err.count("\n") == 1
    assert err.startswith(f"astro-experiments: error: --params {params}: ")  # where it came from
    assert not flown and not out.exists()


def test_cli_a_scenario_named_twice_runs_once(fake_core, tmp_path):
    out = tmp_path / "rep"
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--scenario", "roll_step", "--defaults"]) == 0
    assert (out / "report.md").read_text(encoding="utf-8").count("`roll_step`: ") == 1


@pytest.mark.parametrize("seeds, msg", [("-1", "must be in 0..4294967295, got -1"),
                                        ("0,x", "must be an integer, got 'x'"),
                                        ("0,0", "0 is repeated (each seed once)"),
                                        ("3,1, 03", "3 is repeated (each seed once)")])
def test_fit_bad_seeds_exit_2_naming_the_entry(seeds, msg, capsys):
    from astro.experiments import fit

    assert fit.main(["--check", "--seeds", seeds]) == 2
    err = capsys.readouterr().err
    assert f"--seeds entry {msg}" in err and err.count("\n") == 1


def test_cli_bad_seed_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--out", "x", "--seed", "banana"])
    assert exc.value.code == 2
    assert "--seed must be an integer" in capsys.readouterr().err


def test_report_table_text_marks_misses(fake_core, prog):
    runs = run.run_many([prog.get("roll_step")], seed=0)
    results = judge.judge(runs)
    txt = report.table_text(results)
    for t, v, ok in results:
        assert t.key in txt
    assert txt.count("ok") + txt.count("MISS") == len(results)


@pytest.mark.parametrize("scenario, existing", [
    ("roll_step", "figures/roll_step.png"),
    ("power_off_0_0", "figures/power_off_0_0_sensors.png"),
    ("pd_roll_step", "figures/pd_roll_step_error.png"),
    ("pd_sweep_d", "figures/sweeps.png"),
    ("roll_step", "report.md"),
])
def test_cli_an_existing_figure_is_refused_before_anything_is_flown(fake_core, tmp_path, capsys,
                                                                     monkeypatch, scenario,
                                                                     existing):
    # GIVEN an --out that already holds one file the run would write
    flown = []
    monkeypatch.setattr(run, "run_many", lambda *a, **k: flown.append(1) or {})
    out = tmp_path / "rep"
    (out / "figures").mkdir(parents=True)
    (out / existing).write_text("x")
    # WHEN run without --force
    assert cli.main(["--out", str(out), "--scenario", scenario, "--defaults"]) == 2
    # THEN one line naming that file, exit 2, nothing flown and the file untouched
    err = capsys.readouterr().err
    assert f"{out / existing} exists (use --force to replace it)" in err
    assert err.count("\n") == 1 and not flown
    assert (out / existing).read_text() == "x"


@pytest.mark.parametrize("existing", ["report.md", "figures/roll_step.png"])
def test_cli_a_dangling_symlink_in_place_of_a_file_is_refused_without_force(
        fake_core, tmp_path, capsys, monkeypatch, existing):
    # GIVEN an --out whose report.md or figure is a symbolic link to nothing (a dangling
    # link counts as existing, as for the station's data files, docs/station.md)
    flown = []
    monkeypatch.setattr(run, "run_many", lambda *a, **k: flown.append(1) or {})
    out = tmp_path / "rep"
    (out / "figures").mkdir(parents=True)
    (out / existing).symlink_to(tmp_path / "nothere")
    # WHEN run without --force
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 2
    # THEN one line naming it, exit 2, nothing flown and the link left as it was
    err = capsys.readouterr().err
    assert f"{out / existing} exists (use --force to replace it)" in err
    assert err.count("\n") == 1 and not flown
    assert (out / existing).is_symlink() and not (tmp_path / "nothere").exists()
    # AND the writers themselves refuse it too (not only the pre-flight check)
    with pytest.raises(FileExistsError, match="exists"):
        figures.write_text_atomic(out / existing, "x")


def test_planned_files_are_the_files_the_report_writes(fake_core, tmp_path, prog):
    # GIVEN a selection with a sweep, a power-off run and a PD run with an error angle
    names = ["pd_sweep_p", "power_off_0_0", "pd_roll_step", "roll_step"]
    runs = run.run_many(run.select(prog, names), seed=0)
    # WHEN the report is written
    report.write(tmp_path, prog, runs, judge.judge(runs), profile="thesis", seed=0,
                 params_note="test")
    # THEN the files the pre-flight check looked at are exactly the files written
    written = {str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file()}
    assert written == set(report.planned_files(prog, runs))


def test_cli_a_selection_names_the_targets_it_leaves_unjudged(fake_core, tmp_path, capsys):
    # GIVEN one D-sweep member, whose limit-cycle target also needs the final-gains PD run
    out = tmp_path / "rep"
    assert cli.main(["--out", str(out), "--scenario", "pd_sweep_d_12", "--defaults"]) == 0
    printed = capsys.readouterr().out
    text = (out / "report.md").read_text(encoding="utf-8")
    # THEN stdout and report.md say which targets were skipped and which runs each lacks
    assert "limit_cycle_d12" in printed and "not judged: needs pd_roll_step_final_pd" in printed
    assert "gauge_noise" in printed and "power_off_0_0, power_off_45_0, power_off_0_45" in printed
    n = len(judge.TARGETS)
    assert f"0 of 0 targets in band; {n} not judged (runs not selected); report:" in printed
    assert f"Not judged here ({n} targets): their runs were not in this selection." in text
    assert "- `limit_cycle_d12` (D gain 12 limit cycles): needs `pd_roll_step_final_pd`" in text
    # AND a selection that judges everything it could lists only what it lacks
    out2 = tmp_path / "rep2"
    assert cli.main(["--out", str(out2), "--scenario", "roll_step", "--defaults"]) == 0
    printed = capsys.readouterr().out
    assert "roll_step_settle" in printed and "roll_step_settle  not judged" not in printed
    assert f"{n - 2} not judged" in printed


def test_report_and_figures_get_the_mode_open_gives(fake_core, tmp_path):
    # GIVEN the process's umask (what a plain open(..., "w") would honour)
    import os
    import stat

    from astro.atomic import NEW_FILE_MODE

    mask = os.umask(0o022)
    os.umask(mask)
    assert NEW_FILE_MODE == 0o666 & ~mask
    if NEW_FILE_MODE == 0o600:
        pytest.skip("this umask makes open()'s mode mkstemp's 0600: nothing to tell apart")
    # WHEN a report is written
    out = tmp_path / "rep"
    assert cli.main(["--out", str(out), "--scenario", "power_off_0_0", "--defaults"]) == 0
    # THEN report.md and every figure have that mode, not mkstemp's 0600
    files = [out / "report.md", *sorted((out / "figures").iterdir())]
    assert len(files) == 3
    for f in files:
        assert stat.S_IMODE(f.stat().st_mode) == NEW_FILE_MODE, f


def test_force_removes_the_figures_only_the_replaced_report_showed(fake_core, tmp_path, capsys):
    # GIVEN a report on roll_step, and a file in figures/ that no report wrote
    out = tmp_path / "rep"
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 0
    (out / "figures" / "mine.png").write_bytes(b"not ours")
    # WHEN pitch_step replaces it with --force
    assert cli.main(["--out", str(out), "--scenario", "pitch_step", "--defaults", "--force"]) == 0
    # THEN roll_step's figure is gone and the new report says so; the other file stays
    figs = sorted(p.name for p in (out / "figures").iterdir())
    assert figs == ["mine.png", "pitch_step.png"]
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "its figures that this report does not show were removed: `roll_step.png`." in text
    # AND a figure both reports show is replaced, not removed
    assert cli.main(["--out", str(out), "--scenario", "pitch_step", "--defaults", "--force"]) == 0
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["mine.png", "pitch_step.png"]
    assert "were removed" not in (out / "report.md").read_text(encoding="utf-8")


def test_force_keeps_the_files_a_report_not_written_here_links(fake_core, tmp_path):
    # GIVEN a hand-written report.md in --out linking a diagram and a data file in figures/
    # (and linking roll_step.png, a name this tool does write)
    out = tmp_path / "rep"
    (out / "figures").mkdir(parents=True)
    (out / "report.md").write_text(
        "# My notes\n\n![my diagram](figures/diagram.png)\n![data](figures/measurements.csv)\n"
        "![old](figures/pitch_step.png)\n", encoding="utf-8")
    for name in ("diagram.png", "measurements.csv", "pitch_step.png"):
        (out / "figures" / name).write_bytes(b"mine")
    # WHEN astro-experiments replaces it with --force
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults", "--force"]) == 0
    # THEN none of them is removed: that report is not one this tool wrote
    figs = sorted(p.name for p in (out / "figures").iterdir())
    assert figs == ["diagram.png", "measurements.csv", "pitch_step.png", "roll_step.png"]
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "were removed" not in text
    # AND the new report lists them as kept, saying why
    assert ("were kept, not removed (the replaced report.md is not one this tool wrote): "
            "`diagram.png`, `measurements.csv`, `pitch_step.png`.") in text
    # AND the new report carries the marker that makes it recognisably this tool's
    assert report.MARKER in text.splitlines()


@pytest.mark.parametrize("marker", [True, False], ids=["marker", "old-header"])
def test_force_removes_only_this_tools_png_names_from_its_own_report(fake_core, tmp_path,
                                                                      marker):
    # GIVEN a report this tool wrote on roll_step (or one from before the marker line, known
    # by its header), to which links to a diagram, a data file and a .png.csv were added
    out = tmp_path / "rep"
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 0
    rep = out / "report.md"
    lines = rep.read_text(encoding="utf-8").splitlines()
    if not marker:
        lines.remove(report.MARKER)
    lines += ["![d](figures/diagram.png)", "![c](figures/measurements.csv)",
              "![e](figures/roll_step.png.csv)"]
    rep.write_text("\n".join(lines) + "\n", encoding="utf-8")
    for name in ("diagram.png", "measurements.csv", "roll_step.png.csv"):
        (out / "figures" / name).write_bytes(b"mine")
    # WHEN pitch_step replaces it with --force
    assert cli.main(["--out", str(out), "--scenario", "pitch_step", "--defaults", "--force"]) == 0
    # THEN only roll_step.png (a figure this tool writes) is removed; the rest stay
    figs = sorted(p.name for p in (out / "figures").iterdir())
    assert figs == ["diagram.png", "measurements.csv", "pitch_step.png", "roll_step.png.csv"]
    text = rep.read_text(encoding="utf-8")
    assert "its figures that this report does not show were removed: `roll_step.png`." in text
    # AND the others are listed as kept, not removed
    assert ("were kept, not removed (they are not figures this tool writes): `diagram.png`, "
            "`measurements.csv`, `roll_step.png.csv`.") in text


def test_own_figures_are_the_png_names_planned_for_some_run(prog):
    # GIVEN the programme
    # WHEN the names --force may remove are listed
    own = report.own_figures(prog)
    # THEN they are sweeps.png and each run's PNGs, sweep members' included, all .png
    assert {"sweeps.png", "roll_step.png", "pitch_step.png", "power_off_0_0_sensors.png",
            "pd_sweep_d_12.png"} <= own
    assert all(n.endswith(".png") and "/" not in n for n in own)
    every = [s.name for s in prog.all_runs()]
    for n in every:
        assert {f.removeprefix("figures/") for f in report.planned_files(prog, [n])
                if f != "report.md"} <= own


def test_a_damaged_fitted_file_does_not_break_params_or_defaults(tmp_path, monkeypatch):
    # GIVEN a fitted_params.toml that is not valid TOML, and a good --params file
    bad = tmp_path / "fitted_params.toml"
    bad.write_text("[params\n", encoding="utf-8")
    monkeypatch.setattr(run, "FITTED_FILE", bad)
    good = tmp_path / "p.toml"
    good.write_text("[params]\na = 1.5\n", encoding="utf-8")
    # WHEN --params FILE is given THEN that file is flown and the fitted file is not read
    assert run.resolve_params(str(good)) == ({"a": 1.5}, f"overrides from {good}")
    # AND --defaults flies the defaults, without claiming they are the fitted set
    assert run.resolve_params(None, use_defaults=True) == (
        {}, "the plant's defaults (docs/plant.md)")
    # AND flying the fitted set itself still says what is wrong with it
    with pytest.raises(ValueError, match="fitted_params.toml: not valid TOML"):
        run.resolve_params(None)


def test_ctrl_c_while_flying_is_one_line_exit_130_and_leaves_no_empty_folder(
        fake_core, tmp_path, capsys, monkeypatch):
    # GIVEN a run interrupted (Ctrl-C) while the scenarios are flown, into a new --out
    def interrupted(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(run, "run_many", interrupted)
    out = tmp_path / "new" / "rep"
    # WHEN it is interrupted THEN one line, no traceback, exit 130 (128 + SIGINT)
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 130
    err = capsys.readouterr().err
    assert err == "astro-experiments: interrupted: nothing written\n"
    # AND the folders it created (out, figures/ and the missing parent) are gone again
    assert not (tmp_path / "new").exists()
    # AND an --out that was there before stays, without the figures/ this run made in it
    out.mkdir(parents=True)
    (out / "notes.txt").write_text("mine")
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 130
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_ctrl_c_while_the_report_is_written_names_what_was_written(fake_core, tmp_path, capsys,
                                                                    monkeypatch):
    # GIVEN a run interrupted after its figures were written, before report.md
    def interrupted(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(report, "write_text_atomic", interrupted)
    out = tmp_path / "rep"
    # WHEN it is interrupted THEN exit 130 and one line naming the figure and the missing report
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 130
    err = capsys.readouterr().err.splitlines()  # the progress line, then the message
    assert err[-1] == (f"astro-experiments: interrupted: wrote figures/roll_step.png in {out} "
                       "but not report.md")
    assert len(err) == 2 and "Traceback" not in "".join(err)
    # AND the figure is whole, no report (nor a temporary file) is left, and figures/ stays
    assert (out / "figures" / "roll_step.png").read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in out.rglob("*")) == ["figures", "roll_step.png"]


def _disk_full_for(monkeypatch, name):
    """Make the atomic write of any file called ``name`` fail as a full disk does, after its
    temporary file was created (the temporary is then removed, as on a real ENOSPC)."""
    from astro import atomic
    real = figures.write_atomic

    def write_atomic(path, fill, **kw):
        if os.path.basename(path) == name:
            def full(fh):
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            return real(path, full, **kw)
        return real(path, fill, **kw)

    monkeypatch.setattr(figures, "write_atomic", write_atomic)
    return atomic


def test_a_full_disk_at_report_md_names_it_and_the_figure_written_exit_1(
        fake_core, tmp_path, capsys, monkeypatch):
    # GIVEN a disk that fills up once the figure is written, as report.md is written
    _disk_full_for(monkeypatch, "report.md")
    out = tmp_path / "rep"
    # WHEN run THEN exit 1 (no usage error) and one line naming the file that failed, why,
    # and what was written (the figure, which a rerun needs --force to replace)
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 1
    err = capsys.readouterr().err.splitlines()  # the progress line, then the message
    assert err[-1] == (f"astro-experiments: error: cannot write {out / 'report.md'}: No space "
                       f"left on device; wrote figures/roll_step.png in {out} but not report.md")
    assert len(err) == 2 and "Errno" not in err[-1]
    # AND the figure is whole and no temporary file is left
    assert (out / "figures" / "roll_step.png").read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in out.rglob("*")) == ["figures", "roll_step.png"]


def test_a_full_disk_at_the_first_figure_removes_the_folders_it_created(
        fake_core, tmp_path, capsys, monkeypatch):
    # GIVEN a disk with no room for the first figure, and an --out (and parent) to create
    _disk_full_for(monkeypatch, "roll_step.png")
    out = tmp_path / "new" / "rep"
    # WHEN run THEN exit 1, one line naming the figure and that nothing was written
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[-1] == (f"astro-experiments: error: cannot write {out / 'figures' / 'roll_step.png'}"
                       ": No space left on device; nothing written")
    # AND the empty folders it created are gone, so a rerun is not blocked by anything
    assert not (tmp_path / "new").exists()


@pytest.fixture
def sigterm_noted():
    """A SIGTERM handler that only notes the signal, so a run that ignores SIGTERM fails its
    test instead of killing pytest; the one before is put back afterwards."""
    noted = []
    saved = signal.signal(signal.SIGTERM, lambda signum, frame: noted.append(signum))
    yield noted
    signal.signal(signal.SIGTERM, saved)


def _sigterm_self(*a, **k):
    """Stands in for a step of the run: sends this process SIGTERM and waits for the
    handler (Python runs it between bytecodes), which must stop the run."""
    os.kill(os.getpid(), signal.SIGTERM)
    for _ in range(1000):
        time.sleep(0.001)
    raise AssertionError("SIGTERM did not stop the run")


def test_sigterm_takes_the_ctrl_c_path_exit_143(fake_core, tmp_path, capsys, monkeypatch,
                                                sigterm_noted):
    # GIVEN a run that receives SIGTERM while the report is being written, its figure done
    monkeypatch.setattr(report, "write_text_atomic", _sigterm_self)
    before = signal.getsignal(signal.SIGTERM)
    out = tmp_path / "rep"
    # WHEN run THEN exit 143 (128 + SIGTERM) and Ctrl-C's one line, no traceback
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 143
    err = capsys.readouterr().err.splitlines()
    assert err[-1] == (f"astro-experiments: interrupted: wrote figures/roll_step.png in {out} "
                       "but not report.md")
    assert "Traceback" not in "".join(err)
    # AND the previous SIGTERM handler is back once main returns (and was not the one run)
    assert signal.getsignal(signal.SIGTERM) is before and not sigterm_noted


def test_sigterm_while_flying_removes_the_folders_it_created(fake_core, tmp_path, capsys,
                                                             monkeypatch, sigterm_noted):
    # GIVEN a run into a new --out that receives SIGTERM while the scenarios are flown
    monkeypatch.setattr(run, "run_many", _sigterm_self)
    out = tmp_path / "new" / "rep"
    # WHEN run THEN exit 143, "nothing written", and no empty folder is left
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 143
    assert capsys.readouterr().err == "astro-experiments: interrupted: nothing written\n"
    assert not (tmp_path / "new").exists()


def test_a_killed_run_s_stale_temporaries_are_removed_a_live_one_kept(
        fake_core, tmp_path, capsys):
    # GIVEN an --out where an earlier run was SIGKILLed before its renames: an old temporary
    # of the figure and of report.md, and a fresh one (a concurrent writer's, still live)
    from astro import atomic
    out = tmp_path / "rep"
    (out / "figures").mkdir(parents=True)
    stale_fig = out / "figures" / ".roll_step.png.fzk51x73.tmp"
    stale_rep = out / ".report.md.kmg4hi2b.tmp"
    live = out / "figures" / ".roll_step.png.abcd1234.tmp"
    for p in (stale_fig, stale_rep, live):
        p.write_bytes(b"half")
    old = time.time() - atomic.STALE_TEMP_AGE_S - 5
    for p in (stale_fig, stale_rep):
        os.utime(p, (old, old))
    # WHEN the run is made again THEN it succeeds, the stale temporaries are gone and the
    # live one is left alone
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 0
    assert sorted(p.name for p in out.rglob("*")) == sorted(
        ["figures", "report.md", "roll_step.png", live.name])


def test_a_dangling_figures_link_is_named_as_such(fake_core, tmp_path, capsys):
    # GIVEN an existing --out whose figures is a symbolic link to nothing
    out = tmp_path / "e"
    out.mkdir()
    (out / "figures").symlink_to(tmp_path / "gone")
    # WHEN run THEN exit 2 and one line naming figures as the problem, not "File exists"
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 2
    err = capsys.readouterr().err
    assert err == (f"astro-experiments: error: --out {out}: {out / 'figures'} is a symbolic "
                   "link to nothing, not the figures' folder\n")
    # AND so is an --out that is itself a dangling link
    dangling = tmp_path / "d"
    dangling.symlink_to(tmp_path / "gone")
    assert cli.main(["--out", str(dangling), "--scenario", "roll_step", "--defaults"]) == 2
    err = capsys.readouterr().err
    assert err == (f"astro-experiments: error: --out {dangling} is a symbolic link to nothing, "
                   "not a directory\n")


def test_an_existing_read_only_out_is_named_not_writable(fake_core, tmp_path, capsys,
                                                         monkeypatch):
    # GIVEN an existing --out in which no folder can be made (a non-root user's read-only
    # folder: root ignores the mode, so the refusal is the mkdir's, as the OS gives it)
    out = tmp_path / "ro"
    out.mkdir()
    real = type(out).mkdir

    def mkdir(self, *a, **k):
        if self.parent == out:
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(self))
        return real(self, *a, **k)

    monkeypatch.setattr(type(out), "mkdir", mkdir)
    # WHEN run THEN one line saying --out exists but cannot be written, not "cannot create it"
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 2
    err = capsys.readouterr().err
    assert err == (f"astro-experiments: error: --out {out}: cannot create {out / 'figures'}: "
                   f"{out} is not writable (Permission denied)\n")
    assert out.is_dir()  # it was there before: it stays
