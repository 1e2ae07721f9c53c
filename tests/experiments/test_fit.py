"""The fit's scoring, its output file and its search methods on a stand-in objective (the
search over the simulator is a command, not a test)."""

import math

import numpy as np
import pytest

from astro.experiments import fit, run
from astro.experiments.targets import BY_KEY


def test_miss_is_zero_inside_and_grows_in_band_widths_outside():
    t = BY_KEY["roll_step_settle"]  # 6-14 s
    assert fit.miss(t, 6.0) == fit.miss(t, 14.0) == 0.0
    assert fit.miss(t, 4.0) == pytest.approx(2 / 8)
    assert fit.miss(t, 18.0) == pytest.approx(4 / 8)
    assert fit.miss(t, math.nan) == 10.0  # "never settled" is the worst miss
    one_sided = BY_KEY["integral_11"]  # >= 1.3
    assert fit.miss(one_sided, 5.0) == 0.0
    assert fit.miss(one_sided, 0.65) == pytest.approx(0.5)


def test_count_objective_counts_misses_and_caps_their_distance():
    t = BY_KEY["roll_step_settle"]  # 6-14 s
    assert fit.miss_count(t, 10.0) == 0.0
    assert fit.miss_count(t, 4.0) == pytest.approx(1.25)
    assert fit.miss_count(t, 40.0) == fit.miss_count(t, math.nan) == 2.0


def test_search_coordinates_round_trip_and_clip():
    for _, frees in fit.STAGES.values():
        for f in frees:
            for x in (f.lo, f.hi, (f.lo + f.hi) / 2):
                assert fit._decode(f, fit._encode(f, x)) == pytest.approx(x, rel=1e-9, abs=1e-12)
            assert fit._decode(f, 1.7) == pytest.approx(f.hi)
            assert fit._decode(f, -0.2) == pytest.approx(f.lo)


def test_every_target_is_fitted_in_exactly_one_stage():
    keys = [k for ks, _ in fit.STAGES.values() for k in ks]
    assert sorted(keys) == sorted(BY_KEY)


def test_written_file_reads_back_with_provenance(tmp_path):
    params = {f.name: (f.lo + f.hi) / 2 for _, fr in fit.STAGES.values() for f in fr}
    text = fit.to_toml(params, {"gyro_noise": 6.0}, (0, 1), {"sensors": 0.0, "dynamics": 0.5},
                       "--budget 10 --seeds 0,1 --write")
    p = tmp_path / "fitted.toml"
    p.write_text(text, encoding="utf-8")
    back = run.load_params(p)
    assert back == pytest.approx(params)
    assert 'source = "fit: rate noise' in text and "plant_default = 6" in text


def test_fitted_files_plant_defaults_are_the_plants_own_table():
    # GIVEN the committed fitted set and the plant's parameter table
    from astro.toml_compat import tomllib

    entries = tomllib.loads(run.FITTED_FILE.read_text(encoding="utf-8"))["params"]
    table = run.plant_defaults()
    # THEN every entry's plant_default is the plant's default as the file writes it (%g),
    # so the annotation cannot go stale when the plant's defaults move
    stale = {k: (e["plant_default"], table[k]) for k, e in entries.items()
             if e["plant_default"] != float(f"{table[k]:g}")}
    assert not stale, (f"stale plant_default (file, plant): {stale}; rewrite with "
                       "fit.refresh_plant_defaults(text, run.plant_defaults())")


def test_refresh_plant_defaults_rewrites_the_entries_and_keeps_the_history():
    # GIVEN a written fitted file with a hand-written history above [params]
    params = {f.name: (f.lo + f.hi) / 2 for _, fr in fit.STAGES.values() for f in fr}
    text = "# history: hand scans\n" + fit.to_toml(params, {"gyro_noise": 6.0}, (0,), {}, "--budget 0 --write")
    # WHEN its plant defaults are refreshed from a new table
    new = fit.refresh_plant_defaults(text, {"gyro_noise": 7.5})
    # THEN the history and the values stay, the default is the new one
    assert new.startswith("# history: hand scans\n")
    assert new.partition("[params]")[0] == text.partition("[params]")[0]
    assert "plant_default = 7.5" in new and "plant_default = 6," not in new
    from astro.toml_compat import tomllib

    assert {k: v["value"] for k, v in tomllib.loads(new)["params"].items()} == pytest.approx(params)


def test_defaults_note_says_when_the_plants_defaults_are_the_fitted_set(monkeypatch):
    # GIVEN the committed fitted set, whose values the plant now has as its defaults
    fitted = run.load_params(run.FITTED_FILE)
    assert fitted and all(run.plant_defaults()[k] == v for k, v in fitted.items())
    # WHEN --defaults is resolved
    params, note = run.resolve_params(None, use_defaults=True)
    # THEN nothing is overridden and the report's note says these are the fitted numbers
    assert params == {}
    assert note == "the plant's defaults (docs/plant.md), which are the fitted set fitted_params.toml"
    assert "each equal to the plant's default" in run.resolve_params(None)[1]
    # AND when one default differs from the fitted value the note does not claim it
    moved = dict(run.plant_defaults(), cg_z_m=-0.004)
    monkeypatch.setattr(run, "plant_defaults", lambda: moved)
    assert run.resolve_params(None, use_defaults=True)[1] == "the plant's defaults (docs/plant.md)"
    assert run.resolve_params(None)[1] == f"the fitted set fitted_params.toml ({len(fitted)} overrides)"


class _Bowl:
    """A stand-in Evaluator: a smooth bowl in physical units, minimum inside the ranges."""

    def __init__(self, frees):
        self.frees = frees
        self.goal = {f.name: f.lo + 0.3 * (f.hi - f.lo) for f in frees}
        self.calls = 0

    def score(self, params):
        self.calls += 1
        return sum(((params[f.name] - self.goal[f.name]) / (f.hi - f.lo)) ** 2 for f in self.frees)


@pytest.mark.parametrize("method", sorted(fit.METHODS))
def test_search_improves_within_budget_and_ranges(method):
    # GIVEN the dynamics stage's parameters, a start at the upper edges and a bowl objective
    frees = fit.STAGES["dynamics"][1]
    ev = _Bowl(frees)
    start = {f.name: f.hi for f in frees}
    start0 = ev.score(start)
    ev.calls = 0
    # WHEN searched with a budget of 120 evaluations
    params, best = fit.METHODS[method](ev, frees, start, 120, np.random.default_rng(1),
                                       log=lambda *a, **k: None)
    # THEN the budget is kept, the result scores what is reported, lies in range and is
    # much better than the start
    assert ev.calls <= 121  # the start point and the budget
    assert best == pytest.approx(ev.score(params))
    assert all(f.lo <= params[f.name] <= f.hi for f in frees)
    assert best < 0.25 * start0


@pytest.mark.parametrize("argv, msg", [
    (["--budget", "-1"], "--budget must be >= 0 (evaluations per stage), got -1"),
    (["--budget", "1.5"], "--budget must be an integer, got '1.5'"),
    (["--method", "cmaes", "--sigma", "-1"], "--sigma must be > 0 and <= 1"),
    (["--method", "cmaes", "--sigma", "0"], "--sigma must be > 0 and <= 1"),
    (["--method", "cmaes", "--sigma", "nan"], "--sigma must be > 0 and <= 1"),
    (["--method", "cmaes", "--sigma", "1.5"], "--sigma must be > 0 and <= 1"),
    (["--method", "cmaes", "--sigma", "x"], "--sigma must be a number, got 'x'"),
    (["--sigma", "0.1"], "--sigma sets the first step of --method cmaes; --method es"),
    (["--check", "--write"], "--check only evaluates the fitted set, so --write would save nothing"),
])
def test_fit_numeric_options_out_of_range_are_one_line_exit_2(argv, msg, capsys, monkeypatch):
    # GIVEN a search that must not start
    monkeypatch.setattr(fit, "fit", lambda *a, **k: pytest.fail("the search ran"))
    # WHEN fit is given a number outside its option's range THEN one line, exit 2
    with pytest.raises(SystemExit) as exc:
        fit.main([*argv, "--seeds", "0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and "usage:" not in err


@pytest.mark.parametrize("item, msg", [
    ("gauge_noise=nan", "--set 'gauge_noise=nan': expected NAME=NUMBER, a finite number"),
    ("gauge_noise=-inf", "--set 'gauge_noise=-inf': expected NAME=NUMBER, a finite number"),
    ("=1", "--set '=1': expected NAME=NUMBER"),
    ("no_such_param=1", "unknown plant parameter 'no_such_param'"),
])
def test_fit_set_values_are_checked_before_anything_runs(fake_core, item, msg, capsys,
                                                         monkeypatch):
    # GIVEN a search and a table that must not start
    monkeypatch.setattr(fit, "fit", lambda *a, **k: pytest.fail("the search ran"))
    monkeypatch.setattr(fit, "print_table", lambda *a, **k: pytest.fail("the table ran"))
    for extra in ([], ["--check"]):
        # WHEN a --set value is not finite, has no name or is not a plant parameter
        # THEN one line naming it, exit 2, and nothing printed first
        assert fit.main(["--set", item, "--seeds", "0", "--from-defaults", *extra]) == 2
        captured = capsys.readouterr()
        assert msg in captured.err and captured.err.count("\n") == 1 and captured.out == ""
        # named as the parser's own errors name the program
        assert captured.err.startswith("python -m astro.experiments.fit: error: ")


def test_fit_write_to_an_out_it_cannot_write_is_refused_before_the_search(fake_core, tmp_path,
                                                                         capsys, monkeypatch):
    # GIVEN a search that must not start, and --out paths --write cannot save to
    monkeypatch.setattr(fit, "fit", lambda *a, **k: pytest.fail("the search ran"))
    (tmp_path / "adir").mkdir()
    for out, msg in ((tmp_path / "missing" / "f.toml", "missing is not a directory"),
                     (tmp_path / "adir", "adir is a directory, not the file to write")):
        # WHEN fit --write is run THEN one line naming --out, exit 2, before any search
        assert fit.main(["--write", "--out", str(out), "--seeds", "0", "--from-defaults"]) == 2
        err = capsys.readouterr().err
        assert f"--out {out}" in err and msg in err and err.count("\n") == 1
    # AND --out without --write (it would be ignored) is refused in one line
    with pytest.raises(SystemExit) as exc:
        fit.main(["--out", str(tmp_path / "f.toml"), "--check"])
    assert exc.value.code == 2
    assert "--out names the file --write saves to" in capsys.readouterr().err


def test_fit_write_records_the_whole_command_and_keeps_the_replaced_history(fake_core, tmp_path,
                                                                          monkeypatch, capsys):
    # GIVEN a fitted file with a history, and a search that returns at once
    params = {f.name: (f.lo + f.hi) / 2 for _, fr in fit.STAGES.values() for f in fr}
    out = tmp_path / "fitted.toml"
    out.write_text("# History: hand scans on seeds 0-19\n"
                   + fit.to_toml(params, {}, (0,), {}, "--budget 0 --write"), encoding="utf-8")
    monkeypatch.setattr(fit, "fit", lambda *a, **k: (params, {"sensors": 0.0}))
    monkeypatch.setattr(fit, "print_table", lambda *a, **k: True)
    monkeypatch.setattr(run, "plant_defaults", lambda: {})
    # WHEN fit --write runs with a stage and a method
    argv = ["--stage", "sensors", "--method", "cmaes", "--budget", "0", "--seeds", "0",
            "--from-defaults", "--write", "--out", str(out)]
    assert fit.main(argv) == 0
    text = out.read_text(encoding="utf-8")
    # THEN the header names every option as typed, and the old history is still there
    assert f"fit --stage sensors --method cmaes --budget 0 --seeds 0 --from-defaults --write --out {out}`" in text
    assert "# History: hand scans on seeds 0-19" in text.partition("[params]")[0]
    assert run.load_params(out) == pytest.approx(params)


def test_fit_write_refuses_to_rewrite_an_installed_package(fake_core, tmp_path, monkeypatch, capsys):
    # GIVEN astro installed (not a checkout): its fitted set is under site-packages
    installed = tmp_path / "lib" / "site-packages" / "astro" / "experiments" / "fitted_params.toml"
    monkeypatch.setattr(run, "FITTED_FILE", installed)
    monkeypatch.setattr(fit, "fit", lambda *a, **k: pytest.fail("the search ran"))
    # WHEN fit --write is run without --out THEN refused in one line, before any search
    with pytest.raises(SystemExit) as exc:
        fit.main(["--write", "--seeds", "0"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "give --out FILE" in err and "site-packages" in err
    assert not installed.exists()


def test_repeated_writes_keep_each_history_once():
    # GIVEN a file with a history, replaced by one write and then by another
    params = {f.name: (f.lo + f.hi) / 2 for _, fr in fit.STAGES.values() for f in fr}
    first = "# History: hand scans\n" + fit.to_toml(params, {}, (0,), {}, "--budget 1 --write")
    second = fit.to_toml(params, {}, (0,), {}, "--budget 2 --write", replaced=first)
    third = fit.to_toml(params, {}, (0,), {}, "--budget 3 --write", replaced=second)
    head = third.partition("[params]")[0]
    # THEN the newest command heads it, every earlier command and the history are kept once,
    # and the boilerplate lines are not stacked up
    assert head.count("# History: hand scans") == 1 and head.count(fit.KEPT_LINE) == 1
    assert all(head.count(f"--budget {n} --write`") == 1 for n in (1, 2, 3))
    assert head.count(fit._HEADER_TEMPLATE[0]) == 1


HEAVY_WET = ["--set", "water_inertia=0", "--set", "mass_dry_kg=260", "--set", "water_carried_kg=200"]


def _no_evaluation(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("a parameter set was evaluated")
    monkeypatch.setattr(fit.Evaluator, "score", refuse)
    monkeypatch.setattr(fit, "print_table", refuse)


def test_a_search_box_the_plant_refuses_in_part_is_refused_before_any_evaluation(monkeypatch,
                                                                                capsys):
    # GIVEN a start the plant accepts (heavier, no water inertia) whose dynamics search box
    # reaches inertia_xx = 8, where the roll inertia about the mass centre is below the
    # plant's minimum, and a fit that must not evaluate anything
    import astro_core

    astro_core.Plant(seed=0, params={"water_inertia": 0, "mass_dry_kg": 260,
                                     "water_carried_kg": 200})
    _no_evaluation(monkeypatch)
    # WHEN the fit is started from it
    assert fit.main([*HEAVY_WET, "--seeds", "0", "--from-defaults", "--budget", "1"]) == 2
    # THEN one line, exit 2: the stage, the corner the plant refuses, the --set values, why
    captured = capsys.readouterr()
    err = captured.err
    assert err.count("\n") == 1 and err.startswith("python -m astro.experiments.fit: error: ")
    assert "the dynamics stage's search box reaches inertia_xx = 8" in err, err
    assert "with --set water_inertia=0 --set mass_dry_kg=260 --set water_carried_kg=200)" in err
    assert "below the plausible minimum" in err
    assert captured.out == ""


def test_the_shipped_search_boxes_fit_the_plant_from_the_defaults_and_the_fitted_set():
    # GIVEN the plant's defaults and the committed fitted set as starts
    for start in ({}, run.resolve_params(None)[0]):
        # WHEN their search boxes are checked THEN every corner is a plant the plant accepts
        fit.check_search_box(start)


def test_a_start_the_plant_refuses_is_named_once_with_its_set_values(monkeypatch, capsys):
    # GIVEN a start whose roll inertia the plant refuses (the cross-parameter check)
    _no_evaluation(monkeypatch)
    for extra in ([], ["--check"]):
        # WHEN the fit (or its check) is started from it
        argv = [*HEAVY_WET, "--set", "inertia_xx=8", "--seeds", "0", "--from-defaults", *extra]
        assert fit.main(argv) == 2
        err = capsys.readouterr().err
        # THEN one line naming the --set values, the plant's reason said once
        assert err.count("\n") == 1
        assert "the start (the plant's defaults" in err and "with --set water_inertia=0 --set " \
            "mass_dry_kg=260 --set water_carried_kg=200 --set inertia_xx=8)" in err, err
        assert err.count("plant parameters") == 1 and "params: " not in err, err
        assert "rejected: params" not in err
