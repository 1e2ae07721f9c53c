"""The Python contract of the plant (issue 4) and its error handling: ValueError naming
what was wrong, never a panic."""

import astro_core
import numpy as np
import pytest


def test_given_step_then_reading_has_4_gauges_and_3_gyros_as_ints():
    r = astro_core.Plant(seed=0).step([0] * 8, 0.4)
    assert len(r.gauges) == 4 and len(r.gyros) == 3
    assert all(isinstance(v, int) for v in r.gauges + r.gyros)


def test_given_truth_then_it_has_angles_depth_position_velocity():
    t = astro_core.Plant(seed=0).truth()
    for name in ("roll", "pitch", "yaw", "depth", "t"):
        assert isinstance(getattr(t, name), float)
    assert len(t.position) == len(t.velocity) == len(t.omega) == len(t.pool_velocity) == 3
    assert t.depth == pytest.approx(6.0)


def test_given_params_override_then_it_is_used_and_reported():
    p = astro_core.Plant(params={"pool_depth_ft": 40.0, "thrust_fwd_n": 25.0})
    d = p.params()
    assert d["pool_depth_ft"] == 40.0 and d["thrust_fwd_n"] == 25.0
    assert d["gauge_spacing_in"] == 31.5


def test_given_param_table_then_every_entry_has_units_range_and_source():
    table = astro_core.plant_param_table()
    assert {e["name"] for e in table} == set(astro_core.Plant().params())
    for e in table:
        assert e["unit"] and e["source"] and e["doc"]
        assert e["min"] <= e["default"] <= e["max"]


@pytest.mark.parametrize("params, needle", [
    ({"thrust": 3.0}, "thrust"),
    ({"thrust_fwd_n": 1e6}, "thrust_fwd_n"),
    ({"thrust_fwd_n": float("nan")}, "thrust_fwd_n"),
    ({"thrust_fwd_n": "x"}, "thrust_fwd_n"),
    ([1, 2], "params"),
])
def test_given_bad_params_then_value_error_names_it(params, needle):
    with pytest.raises(ValueError, match=needle):
        astro_core.Plant(params=params)


@pytest.mark.parametrize("motors, needle", [
    ([0] * 7, "8 values"),
    ([0, 0, 16, 0, 0, 0, 0, 0], r"motors\[2\]"),
    ([0, 0, 0, 0, 0, 0, 0, 1.5], r"motors\[7\]"),
    ("abcdefgh", "motors"),
    (None, "motors"),
])
def test_given_bad_motors_then_value_error_names_them(motors, needle):
    with pytest.raises(ValueError, match=needle):
        astro_core.Plant().step(motors, 0.1)


@pytest.mark.parametrize("dt", [0.0, -1.0, float("nan"), float("inf"), 1e9])
def test_given_bad_dt_then_value_error(dt):
    with pytest.raises(ValueError, match="dt"):
        astro_core.Plant().step([0] * 8, dt)


def test_given_bad_schedule_calls_then_value_error():
    p = astro_core.Plant()
    with pytest.raises(ValueError, match="frame"):
        p.push(0.0, 1.0, force=(1, 0, 0), frame="world")
    with pytest.raises(ValueError, match="box"):
        p.leak(1.0, "galley")
    with pytest.raises(ValueError, match="direction"):
        p.jet((0, 6, -1), (0, 0, 0), 10.0)
    with pytest.raises(ValueError, match="force"):
        p.push(0.0, 1.0, force=(1, 0))


def test_given_same_seed_then_identical_readings_and_other_seed_differs():
    def run(seed):
        p = astro_core.Plant(seed=seed)
        p.random_push(1.0, 2.0, force=20.0, torque=10.0)
        p.jet((0.0, 5.0, -2.0), (0.0, -1.0, 0.0), 10.0, gust=0.3)
        return [p.step([3, -3, 2, -2, 1, -1, 4, -4], 0.4).gauges for _ in range(40)], p.truth().roll

    assert run(11) == run(11)
    assert run(11) != run(12)


def test_given_scenario_then_arrays_have_one_row_per_cycle():
    r = astro_core.run_closed_loop({"duration": 8.0, "control_period": 0.4, "euler": [10, 0]}, seed=0)
    n = 20
    for k in ("t", "roll", "pitch", "yaw", "depth", "est_roll", "est_pitch", "theta_e", "panel"):
        assert r[k].shape == (n,), k
    assert r["motors"].shape == (n, 8) and r["gauges"].shape == (n, 4) and r["gyros"].shape == (n, 3)
    assert r["position"].shape == (n, 3) and r["omega"].shape == (n, 3)
    assert np.allclose(np.diff(r["t"]), 0.4)
    assert np.all(np.abs(r["motors"]) <= 15)


def test_given_same_seed_then_runner_is_deterministic():
    sc = {"duration": 20.0, "euler": [[0, 45, 0], [10, 0, 0]],
          "pushes": [{"t": 5, "duration": 1, "random": True, "torque": 30.0}]}
    a = astro_core.run_closed_loop(sc, seed=3)
    b = astro_core.run_closed_loop(sc, seed=3)
    c = astro_core.run_closed_loop(sc, seed=4)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a["gauges"], c["gauges"])


@pytest.mark.parametrize("scenario, needle", [
    ({"duratoin": 5}, "duratoin"),
    ({"duration": -1}, "duration"),
    ({"control_period": 0}, "control_period"),
    ({"panel": 300}, "panel"),
    ({"euler": [[0, 45]]}, "euler"),
    ({"gains": {"p": [8, 8]}}, "gains"),
    ({"gains": {"q": [8, 8, 8]}}, "q"),
    ({"pushes": [{"t": 0, "bogus": 1}]}, "bogus"),
    ({"leaks": [{"t": 0, "box": "hull"}]}, "box"),
    ({"jets": [{"position": [10, 0, -1], "direction": [-1, 0, 0], "strength": 10, "t_start": 5, "t_end": 1}]},
     r"scenario\.jets\[0\]\.t_end = 1 s is before scenario\.jets\[0\]\.t_start = 5 s"),
    ({"params": {"nope": 1}}, "nope"),
    ({"initial": {"depth": "deep"}}, "depth"),
    ("not a dict", "scenario"),
])
def test_given_bad_scenario_then_value_error_names_the_field(scenario, needle):
    with pytest.raises(ValueError, match=needle):
        astro_core.run_closed_loop(scenario)


@pytest.mark.parametrize("seed", [-1, 1.5, "x", 2**64, True])
def test_given_bad_seed_then_value_error(seed):
    with pytest.raises(ValueError, match="seed"):
        astro_core.Plant(seed=seed)
    with pytest.raises(ValueError, match="seed"):
        astro_core.run_closed_loop({"duration": 1.0}, seed=seed)


def test_given_seed_out_of_range_then_the_message_gives_the_inclusive_range():
    # GIVEN 2**64, one past the largest seed WHEN refused THEN the range printed allows none past it
    with pytest.raises(ValueError, match=r"0\.\.2\*\*64-1"):
        astro_core.Plant(seed=2**64)
    astro_core.Plant(seed=2**64 - 1)


def test_whole_valued_floats_count_as_integers_as_in_the_controller():
    # GIVEN a schedule built with numpy (floats) and float thruster levels
    euler = np.linspace(0, 45, 2)  # [0.0, 45.0]
    sc = {"duration": 2.0, "euler": [[0.0, float(euler[1]), 0.0]], "panel": 236.0,
          "gains": {"p": [9.0, 9, 9]}}
    # WHEN run THEN they fly as the integers they hold
    a = astro_core.run_closed_loop(sc, seed=0)
    b = astro_core.run_closed_loop({"duration": 2.0, "euler": [[0, 45, 0]], "panel": 236,
                                    "gains": {"p": [9, 9, 9]}}, seed=0)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    r1, r2 = astro_core.Plant(seed=0).step(np.zeros(8), 0.4), astro_core.Plant(seed=0).step([0] * 8, 0.4)
    assert (r1.gauges, r1.gyros) == (r2.gauges, r2.gyros)
    # AND a fraction, NaN or a bool is still refused, named
    for bad in (45.5, float("nan"), True):
        with pytest.raises(ValueError, match=r"scenario\.euler\[0\] = .* is not an integer"):
            astro_core.run_closed_loop({"duration": 1.0, "euler": [bad, 0]})


def test_given_vehicle_behind_a_jets_nozzle_then_the_jet_leaves_it_alone():
    # GIVEN a 50 N jet 1 m from the vehicle, its nozzle pointing away from it (the vehicle
    # is upstream, behind the nozzle), and the same jet turned to point at it
    def vx(direction):
        p = astro_core.Plant(seed=1)
        p.jet((-1.0, 0.0, -1.83), direction, 50.0)
        # WHEN it drifts 2 s
        p.advance([0] * 8, 2.0)
        return p.truth().pool_velocity[0]

    # THEN behind the nozzle nothing pulls it (it was drawn toward the nozzle at −0.19 m/s),
    # in front it is blown away from it as before
    assert abs(vx((-1.0, 0.0, 0.0))) < 0.01
    assert vx((1.0, 0.0, 0.0)) > 0.1


@pytest.mark.parametrize("scenario", [{"duration": 0.3}, {"duration": 1, "control_period": 5}])
def test_given_duration_shorter_than_one_control_period_then_value_error_names_both(scenario):
    # GIVEN a run with no whole control cycle in it (each cycle flies its full period)
    # WHEN run THEN a ValueError names duration and control_period, not 0-row arrays
    with pytest.raises(ValueError, match=r"^scenario\.duration = .* s is shorter than one scenario\.control_period = "
                       r".* s: .* duration must be at least control_period"):
        astro_core.run_closed_loop(scenario)
    # AND one whole period is the one cycle at t = 0
    r = astro_core.run_closed_loop({**scenario, "duration": scenario.get("control_period", 0.4)})
    assert list(r["t"]) == [0.0]
