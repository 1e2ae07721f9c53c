"""Bad input to the plant's Python API (API review of issue 4): a ValueError that names what
was wrong and where, never NaN passed on as readings, and exceptions that are not about the
value (KeyboardInterrupt, MemoryError) reaching the caller unchanged."""

import ast
import inspect
import math
import re
import warnings
from pathlib import Path

import astro_core
import numpy as np
import pytest

OFF = [0] * 8
STUB = Path(astro_core.__file__).with_name("__init__.pyi")


# --- 1a. positions outside the pool ---------------------------------------------------------

@pytest.mark.parametrize("pose, needle", [
    # level and end-on to the walls at x = ±11.43 m the hull's half length (16.75 in, more than
    # the 16 in across the flats) narrows the box's ±11.023 m: the message prints what is allowed
    ({"x": 100.0}, r"x = 100(\.0)? m is outside the pool: x must be in -11\.005\.\.11\.005 m at this attitude"),
    ({"x": 100.0, "yaw": 90.0}, r"x = 100(\.0)? m is outside the pool: x must be in -11\.023\.\.11\.023 m \("),
    ({"x": 12.0}, r"x = 12(\.0)? m is outside the pool"),
    ({"x": -11.2}, r"x = -11\.2 m is outside the pool"),
    ({"y": -6.5}, r"y = -6\.5 m is outside the pool: y must be in -5\.593\.\.5\.593 m"),
    ({"depth": 20.0}, r"depth = 20(\.0)? ft is outside the pool: depth must be at most 10\.666 ft"),
    ({"depth": 1000.0}, r"depth = 1000(\.0)? ft is outside the pool"),
])
def test_given_position_outside_the_pool_when_set_pose_then_value_error_names_it_and_its_range(pose, needle):
    p = astro_core.Plant(seed=0)
    with pytest.raises(ValueError, match=needle):
        p.set_pose(**pose)
    assert p.truth().depth == pytest.approx(6.0)  # nothing changed


def test_given_tank_option_then_the_depth_limit_follows_the_pool():
    p = astro_core.Plant(seed=0, params={"pool_depth_ft": 40.0})
    p.set_pose(depth=38.0)
    with pytest.raises(ValueError, match=r"at most 38\.666 ft"):
        p.set_pose(depth=39.0)


@pytest.mark.parametrize("pose", [
    {"depth": -3.0},  # in air above the surface: modelled (gauges read their offsets)
    {"depth": 0.0},  # breaching the surface
    {"depth": 10.0, "pitch": 45.0},  # near the bottom, tilted: no hull corner in it
    {"x": 11.0, "y": -5.5},
])
def test_given_position_the_model_handles_when_set_pose_then_it_is_accepted_and_flies(pose):
    p = astro_core.Plant(seed=0)
    p.set_pose(**pose)
    p.step(OFF, 0.4)
    t = p.truth()
    assert all(math.isfinite(v) for v in (t.roll, t.pitch, t.depth, *t.position, *t.velocity))


def test_given_heavy_vehicle_placed_level_at_the_depth_limit_then_it_rests_there_unflung(balanced):
    # The limit is where the hull's flat just touches the bottom: the contact model agrees.
    p = astro_core.Plant(seed=0, params={**balanced, "net_buoyancy_n": -60.0})
    p.set_pose(depth=10.66)  # the flat 2 mm above the bottom (limit 10.6667 ft)
    p.advance(OFF, 2.0)
    assert max(abs(v) for v in p.truth().pool_velocity) < 0.01


def _printed_limit(msg):
    """The limits in "at this attitude depth must be at most 10.073 ft (…" or "x must be in a..b m"."""
    m = re.search(r"at this attitude \w+ must be (?:at most|in) (-?\d+\.\d+)(?:\.\.(-?\d+\.\d+))? (?:ft|m)", msg)
    assert m, msg
    return [float(v) for v in m.groups() if v is not None]


@pytest.mark.parametrize("pose, key", [
    ({"depth": 10.666, "pitch": 45.0}, "depth"),  # the tester's: thrown from 10.666 to 0.45 ft
    ({"depth": 10.6, "roll": 45.0, "pitch": 45.0}, "depth"),
    ({"depth": 10.6, "roll": 30.0, "pitch": 35.0}, "depth"),
    ({"x": 11.023, "yaw": 45.0}, "x"),  # thrown back to x = 7.2 m
    ({"y": -5.593, "yaw": 30.0}, "y"),
])
def test_given_pose_whose_hull_is_in_the_bottom_or_a_wall_at_its_attitude_when_set_pose_then_refused_and_the_printed_limit_is_accepted(pose, key):
    # GIVEN a pose inside the box of positions, but with hull corners deep in the bottom or
    # a wall at its attitude
    p = astro_core.Plant(seed=1)
    # WHEN placed THEN refused: the coordinate, the attitude, the overlap and the limit there
    with pytest.raises(ValueError, match=rf"^{key} = .* at roll .*°, pitch .*°, yaw .*° puts the hull \d\.\d{{3}} m into the "
                       rf"(bottom|wall at {key} = -?[\d.]+ m): at this attitude {key} must be") as e:
        p.set_pose(**pose)
    assert p.truth().depth == pytest.approx(6.0)  # nothing changed
    # AND each limit the message prints is accepted
    for v in _printed_limit(str(e.value)):
        p.set_pose(**{**pose, key: v})


def test_given_tilted_pose_at_its_printed_depth_limit_then_the_vehicle_settles_unthrown():
    # GIVEN the vehicle placed at 45° pitch as deep as set_pose allows there
    p = astro_core.Plant(seed=1)
    with pytest.raises(ValueError, match=r"^depth = 10\.666 ft at roll 0°, pitch 45°, yaw 0° puts the hull 0\.182 m into "
                       r"the bottom: at this attitude depth must be at most 10\.073 ft") as e:
        p.set_pose(depth=10.666, pitch=45.0)
    [d] = _printed_limit(str(e.value))
    p.set_pose(depth=d, pitch=45.0)
    # WHEN it flies 4 s with the thrusters off
    least = d
    for _ in range(400):
        p.advance(OFF, 0.01)
        least = min(least, p.truth().depth)
    # THEN it stays by the bottom (from 10.666 ft it shot up to 0.45 ft at 3 m/s)
    assert least > d - 0.2, least


def test_given_scenario_initial_tilted_into_the_bottom_then_value_error_names_the_path():
    # GIVEN the tester's run: start at 45° pitch at 10.6 ft (it reached 0.54 ft within 3 s)
    # WHEN run THEN refused, naming scenario.initial.depth and the limit at that attitude
    with pytest.raises(ValueError, match=r"^scenario\.initial\.depth = 10\.6 ft at roll 0°, pitch 45°, yaw 0° puts the "
                       r"hull .* at this attitude depth must be at most 10\.073 ft"):
        astro_core.run_closed_loop({"initial": {"pitch": 45, "depth": 10.6}, "duration": 6, "panel": 0})


def test_given_scenario_initial_outside_the_pool_then_value_error_names_the_path():
    with pytest.raises(ValueError, match=r"scenario\.initial\.x = 100(\.0)? m is outside the pool"):
        astro_core.run_closed_loop({"duration": 2, "initial": {"x": 100}})
    with pytest.raises(ValueError, match=r"scenario\.initial\.depth = 20(\.0)? ft is outside"):
        astro_core.run_closed_loop({"duration": 2, "initial": {"depth": 20.0}, "zero_first": False})


@pytest.mark.parametrize("call, needle", [
    (lambda p: p.hold(0, 10, position=(0, 0, -100)), r"position = \(0(\.0)?, 0(\.0)?, -100(\.0)?\) m is outside the pool: z must be"),
    (lambda p: p.hold(0, 10, position=(50, 0, -1)), r"position = \(50(\.0)?, 0(\.0)?, -1(\.0)?\) m is outside the pool: x must be"),
    (lambda p: p.jet((100, 0, -1), (1, 0, 0), 10), r"position = \(100(\.0)?, 0(\.0)?, -1(\.0)?\) m is not in the pool's water"),
    (lambda p: p.jet((0, 0, 1), (1, 0, 0), 10), r"position = .* is not in the pool's water"),
    (lambda p: p.jet((11, 0, -1), (-1, 0, 0), -10), r"strength = -10(\.0)? N must be >= 0"),
    (lambda p: p.random_push(0, 1, force=-5), r"force = -5(\.0)? N must be >= 0: a random push's size"),
    (lambda p: p.random_push(0, 1, torque=-1), r"torque = -1(\.0)? N m must be >= 0"),
])
def test_given_hold_jet_or_random_push_outside_what_the_model_means_then_value_error_names_it(call, needle):
    # GIVEN a hold below the bottom or in a wall, a nozzle out of the water, a negative size
    p, fresh = astro_core.Plant(seed=0), astro_core.Plant(seed=0)
    # WHEN added THEN refused, naming the argument, and nothing is added: the plant flies
    # on exactly as one that was never asked
    with pytest.raises(ValueError, match=needle):
        call(p)
    for q in (p, fresh):
        q.advance([0] * 8, 3.0)
    assert p.truth().position == fresh.truth().position and not p.holding


def test_given_a_nozzle_on_the_wall_then_the_jet_is_accepted():
    p = astro_core.Plant(seed=0)
    p.jet((11.43, 0, -1), (-1, 0, 0), 10)  # the end wall, 1 m down


@pytest.mark.parametrize("entry, path", [
    ({"holds": [{"t": 0, "duration": 5, "position": [0, 0, -100]}]}, r"scenario\.holds\[0\]\.position = .* m is outside the pool: z must be"),
    ({"jets": [{"position": [0, 0, 5], "direction": [1, 0, 0], "strength": 10}]}, r"scenario\.jets\[0\]\.position = "),
    ({"pushes": [{"t": 1, "random": True, "force": -3}]}, r"scenario\.pushes\[0\]\.force = -3(\.0)? N must be >= 0"),
])
def test_given_scenario_hold_jet_or_random_push_outside_the_model_then_the_runner_names_the_path(entry, path):
    with pytest.raises(ValueError, match=path):
        astro_core.run_closed_loop({"duration": 2.0, **entry}, seed=0)


def test_given_pool_shallower_than_the_trim_depth_then_plant_refuses_to_start_in_the_bottom():
    # GIVEN only the pool changed, too shallow for the default 6 ft trim depth
    # WHEN the plant is made THEN the error names pool_depth_ft, and both ways out
    with pytest.raises(ValueError, match=r'^params\["pool_depth_ft"\] = 4(\.0)? ft is too shallow: the plant starts at '
                       r"the trim depth, trim_depth_ft = 6(\.0)? ft \(its default\), so pool_depth_ft must be at least "
                       r"7\.334 ft .*; or set trim_depth_ft to at most 2\.666 ft as well") as e:
        astro_core.Plant(params={"pool_depth_ft": 4.0})
    # AND each way out the message prints is accepted
    assert astro_core.Plant(params={"pool_depth_ft": 7.334}).truth().depth == pytest.approx(6.0)
    p = astro_core.Plant(params={"pool_depth_ft": 4.0, "trim_depth_ft": 2.666})
    assert p.truth().depth == pytest.approx(2.666)


def test_given_trim_depth_just_below_the_limit_then_the_error_prints_the_limit_rounded_inward():
    # GIVEN only trim_depth_ft set, 0.0003 ft past the 10.6667 ft limit of the 12 ft pool
    # WHEN the plant is made THEN the error names trim_depth_ft and prints 10.666 (10.667
    # is itself refused), with advice that fits a caller who set nothing else
    with pytest.raises(ValueError) as e:
        astro_core.Plant(params={"trim_depth_ft": 10.667})
    msg = str(e.value)
    assert msg.startswith('params["trim_depth_ft"] = 10.667 ft is outside a pool_depth_ft = 12 ft pool: the plant '
                          "starts at the trim depth, which must be at most 10.666 ft there"), msg
    assert msg.endswith("lower trim_depth_ft, or deepen pool_depth_ft to at least 12.001 ft"), msg
    assert "as well" not in msg
    # AND both limits it prints are accepted
    astro_core.Plant(params={"trim_depth_ft": 10.666})
    astro_core.Plant(params={"trim_depth_ft": 10.667, "pool_depth_ft": 12.001})


@pytest.mark.parametrize("params, key", [
    ({"pool_depth_ft": 5}, "pool_depth_ft"),
    ({"trim_depth_ft": 11}, "trim_depth_ft"),
    ({"trim_depth_ft": 11, "pool_depth_ft": 12}, "trim_depth_ft"),
])
def test_given_scenario_params_that_put_the_default_start_in_the_bottom_then_the_error_names_the_param(params, key):
    # GIVEN a scenario with no `initial`: it starts at the params' trim depth
    # WHEN that is in the bottom THEN the error names scenario.params[key], as Plant(params=…)
    # does, not a scenario.initial.depth the caller never wrote
    with pytest.raises(ValueError, match=rf'^scenario\.params\["{key}"\] = ') as e:
        astro_core.run_closed_loop({"params": params, "duration": 2})
    assert "initial" not in str(e.value)
    # AND with an attitude but no depth in `initial` too, the start is checked at it
    with pytest.raises(ValueError, match=r'^scenario\.params\["trim_depth_ft"\] = 10\.5 ft .* the trim depth at roll 0°, '
                       r"pitch 45°, yaw 0°, which must be at most 10\.073 ft"):
        astro_core.run_closed_loop({"params": {"trim_depth_ft": 10.5}, "initial": {"pitch": 45}, "duration": 2})


# --- 1c. divergence ---------------------------------------------------------------------------

def _diverging_plants():
    a = astro_core.Plant(seed=0)
    a.push(0.0, 0.05, torque=[1e9, 0.0, 0.0])  # (set_velocity refuses a speed beyond 30 m/s)
    b = astro_core.Plant(seed=0)
    b.push(0.0, 1.0, force=[1e9, 0.0, 0.0])
    return [a, b]


@pytest.mark.parametrize("k", [0, 1], ids=["torque-1e9", "push-1e9"])
def test_given_state_driven_non_finite_when_stepping_then_value_error_says_what_and_when(k):
    p = _diverging_plants()[k]
    with pytest.raises(ValueError, match=r"diverged: .*velocity.* from t = 0\.000 s to t = 0\.400 s"):
        p.step(OFF, 0.4)
    # and it stays diverged (no NaN readings, no count 0 from a NaN gyro) until re-placed
    with pytest.raises(ValueError, match="diverged"):
        p.sample()
    with pytest.raises(ValueError, match="until set_pose"):
        p.advance(OFF, 0.4)


def test_given_diverged_plant_when_placed_again_then_it_flies_normally():
    p = _diverging_plants()[0]
    with pytest.raises(ValueError, match="diverged"):
        p.step(OFF, 0.4)
    p.set_pose()
    r = p.step(OFF, 0.4)
    assert all(1000 < c < 3000 for c in r.gauges + r.gyros)


def test_given_scenario_that_diverges_then_runner_raises_with_the_scenario_time():
    sc = {"duration": 4.0, "pushes": [{"t": 1.0, "duration": 1.0, "force": [1e9, 0, 0]}]}
    with pytest.raises(ValueError, match=r"diverged: .* from t = 0\.800 s to t = 1\.200 s"):
        astro_core.run_closed_loop(sc, seed=0)


# --- 2. non-number arguments are ValueErrors naming them --------------------------------------

@pytest.mark.parametrize("call, needle", [
    (lambda p: p.set_pose(roll="1"), "roll"),
    (lambda p: p.set_pose(x=None), "x"),
    (lambda p: p.set_pose(depth="deep"), "depth"),
    (lambda p: p.push("0", 1), "t_start"),
    (lambda p: p.push(0, [1]), "duration"),
    (lambda p: p.push(0, 1, frame=None), "frame"),
    (lambda p: p.push(0, 1, frame=3), "frame"),
    (lambda p: p.random_push(0, 1, force="20"), "force"),
    (lambda p: p.hold("a", 1), "t_start"),
    (lambda p: p.hold(0, 1, yaw="north"), "yaw"),
    (lambda p: p.hold(0, -1), "duration"),
    (lambda p: p.leak("0", "camera"), r"\bt\b"),
    (lambda p: p.leak(0, 3), "box"),
    (lambda p: p.jet((0, 5, -1), (0, -1, 0), "strong"), "strength"),
    (lambda p: p.jet((0, 5, -1), (0, -1, 0), 10.0, radius=None), "radius"),
    (lambda p: p.jet((0, 5, -1), (0, -1, 0), 10.0, t_end=float("nan")), "t_end"),
    (lambda p: p.jet((0, 5, -1), (0, -1, 0), 10.0, t_start=5, t_end=1), r"t_end = 1 s is before t_start = 5 s"),
    # a bool is an int to Python, but True as a thrust level or an angle is a slip
    (lambda p: p.step([True] + [0] * 7, 0.4), r"motors\[0\] = True"),
    (lambda p: p.set_pose(roll=True), "roll"),
    (lambda p: p.push(0, 1, force=(False, 0, 0)), r"force\[0\]"),
])
def test_given_wrong_type_for_a_plant_method_argument_then_value_error_names_it(call, needle):
    with pytest.raises(ValueError, match=needle) as e:
        call(astro_core.Plant(seed=0))
    assert not isinstance(e.value, TypeError)


def test_given_defaults_and_infinite_jet_end_then_methods_still_accept_them():
    p = astro_core.Plant(seed=0)
    p.set_pose()
    p.push(0, 1)
    p.random_push(0, 1)
    p.hold(0, 1, yaw=None, position=None)
    p.jet((0, 5, -1), (0, -1, 0), 10.0, t_end=float("inf"))
    p.leak(0.5, "camera")
    p.step(OFF, 0.4)


# --- 3. out-of-range ints say so ----------------------------------------------------------------

@pytest.mark.parametrize("big", [2**70, -(2**70)])
def test_given_motor_level_too_big_for_an_int64_then_it_is_reported_out_of_range(big):
    with pytest.raises(ValueError, match=r"motors\[0\] = -?\d+ is outside -15\.\.15"):
        astro_core.Plant().step([big] + [0] * 7, 0.1)


def test_given_too_large_number_then_message_is_short_and_says_so():
    with pytest.raises(ValueError, match="dt = .* is too large") as e:
        astro_core.Plant().step(OFF, 2**2000)
    assert len(str(e.value)) < 200


# --- 4. exceptions that are not about the value propagate unchanged -----------------------------

class _Interrupting:
    def __iter__(self):
        raise KeyboardInterrupt


def _out_of_memory():
    yield 0
    raise MemoryError


class _InterruptingFloat:
    def __float__(self):
        raise KeyboardInterrupt


class _InterruptingIndex:
    def __index__(self):
        raise KeyboardInterrupt


@pytest.mark.parametrize("call, exc", [
    (lambda: astro_core.Plant().step(_Interrupting(), 0.1), KeyboardInterrupt),
    (lambda: astro_core.Plant().step(_out_of_memory(), 0.1), MemoryError),
    (lambda: astro_core.Plant().step(OFF, _InterruptingFloat()), KeyboardInterrupt),
    (lambda: astro_core.Plant().step([_InterruptingIndex()] + [0] * 7, 0.1), KeyboardInterrupt),
    (lambda: astro_core.Plant().set_velocity(velocity=_Interrupting()), KeyboardInterrupt),
    (lambda: astro_core.Plant().set_pose(roll=_InterruptingFloat()), KeyboardInterrupt),
    (lambda: astro_core.run_closed_loop({"duration": 1, "euler": _Interrupting()}), KeyboardInterrupt),
    (lambda: astro_core.run_closed_loop({"duration": 1, "thc": [_InterruptingIndex(), 0, 0]}), KeyboardInterrupt),
    (lambda: astro_core.run_closed_loop({"duration": 1, "pushes": _out_of_memory()}), MemoryError),
])
def test_given_interrupt_or_memory_error_while_reading_input_then_it_propagates_unchanged(call, exc):
    with pytest.raises(exc):
        call()


def test_given_wrong_type_then_the_original_type_error_is_kept_as_the_cause():
    with pytest.raises(ValueError) as e:
        astro_core.Plant().step(OFF, "fast")
    assert isinstance(e.value.__cause__, TypeError)


# --- 5. scenario errors name the full path ------------------------------------------------------

@pytest.mark.parametrize("scenario, path", [
    ({"pushes": [{"frame": "x"}]}, "scenario.pushes[0].frame"),
    ({"pushes": [{}, {"frame": 1}]}, "scenario.pushes[1].frame"),
    ({"pushes": [{"duration": -1}]}, "scenario.pushes[0].duration"),
    ({"pushes": [{"random": True, "duration": -1}]}, "scenario.pushes[0].duration"),
    ({"pushes": [{"force": [1, 0]}]}, "scenario.pushes[0].force"),
    ({"holds": [{"position": [0, 0]}]}, "scenario.holds[0].position"),
    ({"holds": [{"duration": -2}]}, "scenario.holds[0].duration"),
    ({"jets": [{"position": [0, 5, -1], "direction": [0, 0, 0], "strength": 10}]}, "scenario.jets[0].direction"),
    ({"jets": [{"position": [0, 5, -1], "direction": [0, -1, 0], "strength": 10, "radius": 0}]}, "scenario.jets[0].radius"),
    ({"gains": [[0, {"p": [1, 2]}]]}, "scenario.gains[0][1].p"),
    ({"gains": {"d": [1, 2, 3, 4]}}, "scenario.gains.d"),
    ({"params": {"nope": 1}}, "scenario.params"),
    ({"duration": -1}, "scenario.duration"),
])
def test_given_bad_value_deep_in_a_scenario_then_value_error_names_its_full_path(scenario, path):
    with pytest.raises(ValueError, match=re.escape(path)):
        astro_core.run_closed_loop({"duration": 2, **scenario} if "duration" not in scenario else scenario)


# --- 6. the stub says what the runtime does -----------------------------------------------------

def _stub_plant_section():
    text = STUB.read_text()
    return ast.parse(text[text.index("# --- plant ---"):])


def _stub_defaults(fn):
    a = fn.args
    names = [x.arg for x in a.args]
    return dict(zip(names[len(names) - len(a.defaults):], (ast.literal_eval(d) for d in a.defaults)))


def test_given_stub_then_plant_and_run_closed_loop_defaults_match_the_runtime():
    tree = _stub_plant_section()
    plant = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Plant")
    init = next(n for n in plant.body if isinstance(n, ast.FunctionDef) and n.name == "__new__")  # pyo3 constructors live on __new__ (stubtest)
    rcl = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "run_closed_loop")
    for stub_fn, runtime in [(init, astro_core.Plant), (rcl, astro_core.run_closed_loop)]:
        sig = inspect.signature(runtime)
        for name, default in _stub_defaults(stub_fn).items():
            assert sig.parameters[name].default == default, (stub_fn.name, name)
    assert "None" in ast.unparse(init.args.args[1].annotation)


def test_given_stub_then_every_public_plant_name_exists_at_runtime():
    tree = _stub_plant_section()
    names = [n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))]
    assert "plant_param_table" in names
    missing = [n for n in names if not n.startswith("_") and not hasattr(astro_core, n)]
    assert not missing, missing


def test_given_stub_param_info_then_it_has_exactly_the_keys_plant_param_table_returns():
    tree = _stub_plant_section()
    info = next(n for n in tree.body if isinstance(n, ast.ClassDef) and "ParamInfo" in n.name)
    keys = {s.target.id for s in info.body if isinstance(s, ast.AnnAssign)}
    for row in astro_core.plant_param_table():
        assert type(row) is dict and set(row) == keys


def test_given_docstrings_then_they_give_units():
    tree = _stub_plant_section()
    plant = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Plant")
    doc = {n.name: ast.get_docstring(n) or "" for n in plant.body if isinstance(n, ast.FunctionDef)}
    assert "ft" in doc["__new__"] and "None" in doc["__new__"]
    assert all(u in doc["truth"] for u in ("degrees", "ft", "m/s", "deg/s", " s"))
    runtime_params = astro_core.Plant.params.__doc__
    assert "unit" in runtime_params and "inches" in runtime_params
    rcl = astro_core.run_closed_loop.__doc__
    assert all(u in rcl for u in (" s ", " ft", " deg", " N m", " m ", "counts"))


def test_given_params_value_that_changes_the_dict_when_read_then_no_panic():
    params = {"thrust_fwd_n": None}

    class Sneaky:
        def __float__(self):
            params["gyro_noise"] = 1.0  # grows the dict while it is being read
            return 20.0

    params["thrust_fwd_n"] = Sneaky()
    p = astro_core.Plant(params=params)
    assert p.params()["thrust_fwd_n"] == 20.0


def test_given_the_limits_a_message_prints_then_they_are_accepted():
    # GIVEN the refusals' printed limits (rounded inward) WHEN used THEN accepted
    p = astro_core.Plant(seed=0)
    msgs = []
    for kw in ({"x": 12.0}, {"y": 7.0}, {"depth": 11.0}):
        with pytest.raises(ValueError) as e:
            p.set_pose(**kw)
        msgs.append(str(e.value))
    x = float(re.search(r"x must be in -?[\d.]+\.\.([\d.]+) m", msgs[0])[1])
    y = float(re.search(r"y must be in -?[\d.]+\.\.([\d.]+) m", msgs[1])[1])
    d = float(re.search(r"at most ([\d.]+) ft", msgs[2])[1])
    # The box's limits are where the hull's flats touch (its least half-width, 16 in): at an
    # attitude that turns a flat to each surface. End-on to the end wall the hull's half
    # length, 16.75 in, reaches 18 mm into it, and set_pose refuses that (see the tilted poses).
    p.set_pose(x=x, depth=d, yaw=90.0)
    p.set_pose(x=-x, depth=d, yaw=-90.0)
    p.set_pose(y=-y, depth=d)
    p.set_pose(y=y, depth=d)
    # AND at the attitude the messages were given for (level), they are accepted too
    p.set_pose(x=x, depth=d)
    p.set_pose(x=-x, y=-y, depth=d)


@pytest.mark.parametrize("att", [
    {}, {"yaw": 90.0}, {"pitch": 45.0}, {"roll": 45.0, "pitch": 45.0}, {"roll": 30.0, "pitch": -35.0, "yaw": 20.0},
    {"roll": 180.0}, {"pitch": 90.0, "yaw": 45.0}, {"roll": -60.0, "yaw": 200.0},
])
@pytest.mark.parametrize("coord, far", [("x", 30.0), ("x", -30.0), ("y", 9.0), ("y", -9.0), ("depth", 30.0)])
def test_given_any_attitude_then_every_limit_a_refusal_prints_is_accepted_there(att, coord, far):
    # GIVEN a pose far outside the pool at some attitude, refused
    p = astro_core.Plant(seed=0)
    with pytest.raises(ValueError) as e:
        p.set_pose(**att, **{coord: far})
    msg = str(e.value)
    # WHEN the limit the message prints on that side is used at the same attitude
    if coord == "depth":
        limit = float(re.search(r"at most ([\d.]+) ft", msg)[1])
    else:
        lo, hi = re.search(rf"{coord} must be in (-?[\d.]+)\.\.(-?[\d.]+) m", msg).groups()
        limit = float(hi if far > 0 else lo)
    # THEN it is accepted (the box message and the attitude's message print the same ranges)
    p.set_pose(**att, **{coord: limit})


# --- 7. second tester round (/tmp/reports/plant2.md) -------------------------------------------

def _run(scenario):
    return astro_core.run_closed_loop({"duration": 0.4, **scenario}, seed=0)


@pytest.mark.parametrize("att", [
    {"pitch": 90.0}, {"pitch": 90.0, "yaw": 30.0}, {"roll": 90.0, "pitch": 80.0}, {"pitch": -75.0, "yaw": 180.0},
    {"roll": 45.0, "pitch": 90.0, "yaw": 90.0},
])
@pytest.mark.parametrize("coord, far", [("x", 30.0), ("x", -30.0), ("y", 9.0), ("y", -9.0)])
def test_given_zero_first_start_outside_the_pool_then_the_printed_range_is_one_the_whole_run_accepts(att, coord, far):
    # GIVEN a start outside the pool at an attitude whose own limit is wider than the level
    # pose's the §4.0 zeroing (zero_first, the default) holds first
    # WHEN run THEN refused, printing the range both poses allow (−11.005..11.005 m for x
    # level end-on, not the start's −11.023..11.023)
    with pytest.raises(ValueError, match=rf"^scenario\.initial\.{coord} = -?{abs(far):g}(\.0)? m is outside the pool") as e:
        _run({"initial": {**att, coord: far}})
    lo, hi = map(float, re.search(rf"{coord} must be in (-?[\d.]+)\.\.(-?[\d.]+) m", str(e.value)).groups())
    # AND the limit printed on that side starts the run at the first try
    _run({"initial": {**att, coord: hi if far > 0 else lo}})
    # AND 2 mm further is refused (the range is not needlessly narrow)
    with pytest.raises(ValueError):
        _run({"initial": {**att, coord: (hi + 0.002) if far > 0 else (lo - 0.002)}})


def test_given_zero_first_and_an_end_on_level_start_then_the_message_says_the_zeroing_sets_the_range():
    # GIVEN x = 30 m at 90° pitch (the start itself would allow the box's 11.023 m)
    with pytest.raises(ValueError) as e:
        _run({"initial": {"x": 30, "pitch": 90}})
    # THEN the range is the level pose's, and the message says why
    assert re.search(r"x must be in -11\.005\.\.11\.005 m, as the §4\.0 zeroing \(zero_first\) holds the vehicle "
                     r"level there first \(at roll 0°, pitch 0°, yaw 0° the hull reaches 0\.425 m", str(e.value)), str(e.value)
    # AND without the zeroing the start's own (the box's) range is printed
    with pytest.raises(ValueError, match=r"x must be in -11\.023\.\.11\.023 m \(the hull's least half-width"):
        _run({"initial": {"x": 30, "pitch": 90}, "zero_first": False})


@pytest.mark.parametrize("pose, coord, wall", [
    ({"x": -12.0, "pitch": 10.0, "yaw": 200.0}, "x", 11.43),
    ({"y": 8.0, "roll": 20.0, "yaw": 30.0}, "y", 6.0),
])
def test_given_a_range_set_by_the_attitude_then_the_bracket_explains_that_number(pose, coord, wall):
    # GIVEN a pose outside the pool whose attitude narrows the box's range
    p = astro_core.Plant(seed=0)
    with pytest.raises(ValueError) as e:
        p.set_pose(**pose)
    msg = str(e.value)
    # THEN the bracket gives the hull's reach toward that wall at this attitude and the 1 mm
    # allowance, and they make the printed limit (not the box's least half-width)
    m = re.search(rf"{coord} must be in (-?[\d.]+)\.\.([\d.]+) m at this attitude \(at roll .*° the hull reaches "
                  rf"([\d.]+) m from the body origin toward the wall at {coord} = -?{wall:g} m, and a placed pose may "
                  rf"be 0\.001 m into it\)$", msg)
    assert m, msg
    hi, reach = float(m[2]), float(m[3])
    assert abs(wall - reach + 0.001 - hi) < 0.0011, msg
    assert "least half-width" not in msg


def test_given_a_depth_set_by_the_attitude_then_the_bracket_gives_the_lowest_corner():
    p = astro_core.Plant(seed=0)
    with pytest.raises(ValueError) as e:
        p.set_pose(depth=30, pitch=45)
    msg = str(e.value)
    m = re.search(r"depth must be at most ([\d.]+) ft at this attitude \(at roll 0°, pitch 45°, yaw 0° the hull's "
                  r"lowest corner is ([\d.]+) m below the body origin, and a placed pose may be 0\.001 m into the "
                  r"bottom at 12 ft", msg)
    assert m, msg
    assert abs((12 * 0.3048 - float(m[2]) + 0.001) / 0.3048 - float(m[1])) < 0.002, msg


@pytest.mark.parametrize("scenario, message", [
    ({"euler": [[0, 45, 0], [1, 45.5, 0]]}, r"scenario.euler[1][1] = 45.5 is not an integer"),
    ({"euler": [[0, 45, 0], [1, 0, 300]]}, r"scenario.euler[1][2] = 300 is outside -255..255"),
    ({"thc": [[0, 128, 128, 300]]}, r"scenario.thc[0][3] = 300 is outside 0..255"),
    ({"rhc": [[0, 128, 300, 128]]}, r"scenario.rhc[0][2] = 300 is outside 0..255"),
    ({"euler": [[0, 45]]}, r"scenario.euler[0] must be [t, roll, pitch], got [0, 45]"),
    ({"euler": [[0, [45, 0]]]}, r"scenario.euler[0] must be [t, roll, pitch], got [0, [45, 0]]"),
    ({"thc": [[0, [128, 128, 128]]]}, r"scenario.thc[0] must be [t, x, y, z], got [0, [128, 128, 128]]"),
    ({"euler": [[0, 45, 0], 5]}, r"scenario.euler[1] must be [t, roll, pitch], got 5"),
    ({"euler": [45, 0, 0]}, r"scenario.euler must be [roll, pitch] or [[t, roll, pitch], …], got [45, 0, 0]"),
    ({"euler": 45}, r"scenario.euler must be [roll, pitch] or [[t, roll, pitch], …], got 45"),
    ({"panel": [[0, 236, 1]]}, r"scenario.panel[0] must be [t, byte], got [0, 236, 1]"),
    ({"gains": [[0]]}, r"scenario.gains[0] must be [t, dict], got [0]"),
])
def test_given_bad_schedule_entry_then_it_is_named_by_its_own_index_and_the_shape_is_said(scenario, message):
    # GIVEN a schedule with a bad entry or a row of the wrong shape (the nested [t, [roll,
    # pitch]] form included: it is refused, not read) WHEN run THEN the message is exactly
    # the path the user wrote and what it must be
    with pytest.raises(ValueError) as e:
        _run({"zero_first": False, **scenario})
    assert str(e.value) == message


def test_given_numpy_schedule_values_then_messages_print_numbers_not_reprs():
    import numpy as np
    # GIVEN numpy scalars and arrays in a schedule
    for scenario, message in [
        ({"euler": [[0, np.float64(45.5), 0]]}, "scenario.euler[0][1] = 45.5 is not an integer"),
        ({"euler": np.array([[0, 45.5, 0]])}, "scenario.euler[0][1] = 45.5 is not an integer"),
        ({"euler": [np.float32(2.5), 0]}, "scenario.euler[0] = 2.5 is not an integer"),
        ({"thc": np.array([[0.0, 128, 128, 300]])}, "scenario.thc[0][3] = 300.0 is outside 0..255"),
    ]:
        # WHEN run THEN the number is printed as a number
        with pytest.raises(ValueError) as e:
            _run({"zero_first": False, **scenario})
        assert str(e.value) == message
    # AND whole numpy values still fly as the integers they hold
    _run({"zero_first": False, "euler": np.array([[0.0, 45.0, 0.0]]), "thc": [np.int64(0), 128, 128]})


@pytest.mark.parametrize("key", ["roll", "pitch", "yaw", "x", "y"])
def test_given_initial_none_then_refused_as_set_pose_refuses_it(key):
    # GIVEN None for a coordinate of initial, which set_pose refuses
    with pytest.raises(ValueError, match=rf"^{key} must be a number, got None$"):
        astro_core.Plant().set_pose(**{key: None})
    # WHEN run THEN the same refusal, named by its path
    with pytest.raises(ValueError, match=rf"^scenario\.initial\.{key} must be a number, got None$"):
        _run({"zero_first": False, "initial": {key: None}})


def test_given_initial_depth_none_then_it_is_the_trim_depth_as_in_set_pose():
    # GIVEN depth None (set_pose's "trim depth") WHEN run THEN it starts at the trim depth
    a = _run({"zero_first": False, "initial": {"depth": None}})
    b = _run({"zero_first": False})
    assert list(a["depth"]) == list(b["depth"])


@pytest.mark.parametrize("position, message", [
    ((0, 0, -3.2513), r"position = (0, 0, -3.2513) m is outside the pool: z must be at least -3.251 m (z up, 0 at the "
                      r"surface; the hull's least half-width, 0.406 m, above the bottom at z = -3.6576 m; deeper, the "
                      r"hull is through the bottom at any attitude)"),
    ((11.1, 0, -1), r"position = (11.1, 0, -1) m is outside the pool: x must be in -11.023..11.023 m (the hull's least "
                    r"half-width, 0.406 m, from the walls at x = ±11.43 m; closer, the hull is in the wall at any attitude)"),
])
def test_given_hold_position_outside_the_box_then_the_message_is_in_metres_as_given(position, message):
    # GIVEN a hold's position in m, z up, just outside the box
    p = astro_core.Plant(seed=0)
    # WHEN added THEN the message gives the position as written and the limit in m, rounded inward
    with pytest.raises(ValueError) as e:
        p.hold(0, 1, position=position)
    assert str(e.value) == message
    # AND the printed limit is accepted
    lim = float(re.search(r"(?:at least |\.\.)(-?[\d.]+) m", message)[1])
    p.hold(0, 1, position=(0, 0, lim) if position[2] < -3 else (lim, 0, -1))
    with pytest.raises(ValueError, match=r"^scenario\.holds\[0\]\.position = \(0, 0, -3\.2513\) m is outside the pool: z"):
        _run({"zero_first": False, "holds": [{"position": [0, 0, -3.2513]}]})


def test_given_scenario_jet_without_strength_then_refused_as_plant_jet_requires_it():
    # GIVEN a jet without strength (Plant.jet requires it; the scenario used to fly 10 N)
    with pytest.raises(TypeError):
        astro_core.Plant().jet((0, 0, -1), (1, 0, 0))
    # WHEN run THEN refused, naming it
    with pytest.raises(ValueError, match=r"^scenario\.jets\[0\]\.strength is required$"):
        _run({"zero_first": False, "jets": [{"position": [0, 0, -1], "direction": [1, 0, 0]}]})


def test_given_docs_then_they_give_the_hull_geometry_the_contact_model_uses():
    # GIVEN the parameters behind the hull's sixteen contact corners
    p = astro_core.Plant().params()
    half_len = (p["shell_length_in"] + p["battery_box_depth_in"] + p["front_lid_depth_in"]) / 2
    doc = " ".join((Path(__file__).parents[2] / "docs" / "plant.md").read_text().split())
    # THEN plant.md says where the hull is, its half length (as computed) and how it rests
    assert f"half length, {half_len:g} in" in doc and "16.7 in" not in doc
    assert "centred lengthwise on the body origin" in doc
    assert "rests on a flat" in doc
    # AND a scenario jet's strength is documented as required
    assert "`strength` are required, as in `Plant.jet`" in doc


# --- unordered containers and byte strings where a vector is expected ------------------------
# docs/controller.md §8 (which "Bad input" in docs/plant.md points to): sets, dicts and strings
# have no order of their own; bytes are integers to Python, never forces or positions.

@pytest.mark.parametrize("call, name", [
    (lambda p: p.step({0, 1, 2, 3, 4, 5, 6, 7}, 0.1), "motors"),
    (lambda p: p.set_velocity(velocity={0.1, 0.2, 0.3}), "velocity"),
    (lambda p: p.set_velocity(omega=frozenset({1.0, 2.0, 3.0})), "omega"),
    (lambda p: p.push(0, 1, force={1.0, 2.0, 3.0}), "force"),
    (lambda p: p.push(0, 1, torque={1.0, 2.0, 3.0}), "torque"),
    (lambda p: p.push(0, 1, force=b"abc"), "force"),
    (lambda p: p.push(0, 1, force=bytearray(b"abc")), "force"),
    (lambda p: p.hold(0, 1, position={0.0, 1.0, -1.0}), "position"),
    (lambda p: p.jet([0.0, 0.0, -1.0], {1.0, 2.0, 0.0}, 5.0), "direction"),
    (lambda p: p.jet({0.0, 1.0, -1.0}, [1.0, 0.0, 0.0], 5.0), "position"),
])
def test_given_a_set_or_bytes_for_a_plant_vector_then_value_error_names_the_argument(call, name):
    # GIVEN a plant WHEN a vector argument is a set (arbitrary order) or a byte string
    p = astro_core.Plant(seed=0)
    before = p.truth().depth
    # THEN ValueError names the argument, as the controller's binding does, and nothing changed
    with pytest.raises(ValueError, match=rf"^{name} must be a sequence of \d+ (numbers|integers), got "):
        call(p)
    assert p.truth().depth == before and p.time == 0.0


@pytest.mark.parametrize("scenario, path", [
    ({"duration": 0.4, "euler": {45, 0}}, r"scenario\.euler must be \[roll, pitch\]"),
    ({"duration": 0.4, "euler": [[0.0, 45, 0], {1.0, 10, 0}]}, r"scenario\.euler\[1\] must be \[t, roll, pitch\]"),
    ({"duration": 0.4, "gains": {"p": {12, 8, 4}}}, r"scenario\.gains\.p must be a sequence of 3 integers"),
    ({"duration": 0.4, "thc": {128, 129, 130}}, r"scenario\.thc must be \[x, y, z\]"),
    ({"duration": 0.4, "rhc": frozenset({128, 129, 130})}, r"scenario\.rhc must be \[x, y, z\]"),
    ({"duration": 0.4, "pushes": [{"force": {1.0, 2.0, 3.0}}]}, r"scenario\.pushes\[0\]\.force must be a sequence of 3 numbers"),
    ({"duration": 0.4, "holds": [{"position": {0.0, 1.0, -1.0}}]}, r"scenario\.holds\[0\]\.position must be a sequence of 3 numbers"),
    ({"duration": 0.4, "jets": [{"position": [0, 0, -1], "direction": {1.0, 2.0, 0.0}, "strength": 1}]},
     r"scenario\.jets\[0\]\.direction must be a sequence of 3 numbers"),
])
def test_given_a_set_in_a_scenario_then_the_runner_refuses_it_by_path(scenario, path):
    # GIVEN a scenario with a set where a sequence belongs WHEN flown THEN ValueError names the path
    with pytest.raises(ValueError, match=path):
        astro_core.run_closed_loop(scenario)


def test_given_bytes_for_motor_levels_then_they_are_read_as_integers_as_the_controller_reads_them():
    # GIVEN motor levels as bytes (integers 0..255 to Python, as hand-controller bytes are)
    p = astro_core.Plant(seed=0)
    # WHEN stepped THEN they are taken as the integers they hold
    p.step(bytes(8), 0.1)
    assert p.time == pytest.approx(0.1)


# --- huge floats in messages -----------------------------------------------------------------

@pytest.mark.parametrize("call, needle", [
    (lambda: astro_core.Plant().step([0] * 8, 1e300), r"^dt = 1e300 s must be finite"),
    (lambda: astro_core.Plant().step([0] * 8, -1e300), r"^dt = -1e300 s must be finite"),
    (lambda: astro_core.Plant().set_pose(depth=1e300), r"^depth = 1e300 ft is outside the pool"),
    (lambda: astro_core.Plant().set_pose(x=-2.5e200), r"^x = -2\.5e200 m is outside the pool"),
    (lambda: astro_core.Plant().push(0, -1e300), r"^duration = -1e300 s must be >= 0"),
    (lambda: astro_core.Plant().hold(0, 1, position=[0, 0, -1e300]), r"^position = \(0, 0, -1e300\) m is outside"),
    (lambda: astro_core.Plant().jet([0, 0, -1], [1, 0, 0], -1e300), r"^strength = -1e300 N must be >= 0"),
    (lambda: astro_core.run_closed_loop({"duration": 1e300}), r"^scenario\.duration = 1e300 s must be in"),
    (lambda: astro_core.run_closed_loop({"duration": 1, "initial": {"depth": 1e300}}), r"^scenario\.initial\.depth = 1e300 ft"),
    (lambda: astro_core.Plant(params={"mass_dry_kg": 1e300}), r"mass_dry_kg = 1e300 is outside"),
    (lambda: astro_core.Plant(seed=0).set_velocity(velocity=[1e300, 0, 0]), r"^velocity = \(1e300, 0, 0\) m/s must be finite"),
    (lambda: astro_core.Plant(seed=0).set_velocity(omega=[0, -1e200, 0]), r"^omega\[1\] = -1e200 deg/s must be finite"),
    (lambda: astro_core.Plant(seed=0).set_velocity(velocity=[1e-300, 31, 0]), r"^velocity = \(1e-300, 31, 0\) m/s must be finite"),
])
def test_given_a_huge_float_then_the_message_prints_it_short(call, needle):
    # GIVEN a number far out of range WHEN refused THEN the message prints it in exponent form
    # on one short line (as a huge int is cut with "…")
    with pytest.raises(ValueError) as e:
        call()
    msg = str(e.value)
    assert re.search(needle, msg), msg
    assert "\n" not in msg and "0000000000" not in msg and len(msg) < 330, msg


def test_given_ordinary_numbers_then_messages_print_them_as_before():
    # GIVEN ordinary out-of-range values WHEN refused THEN they print as Rust's plain Display
    with pytest.raises(ValueError, match=r"^dt = 5000 s must be finite"):
        astro_core.Plant().step([0] * 8, 5000.0)
    with pytest.raises(ValueError, match=r"^scenario\.duration = 0\.0001 s is shorter"):
        astro_core.run_closed_loop({"duration": 0.0001})


# --- masked arrays ---------------------------------------------------------------------------

@pytest.mark.parametrize("call, message", [
    (lambda p, v: p.set_velocity(velocity=v), r"^velocity\[1\] = masked is not a number$"),
    (lambda p, v: p.set_velocity(omega=v), r"^omega\[1\] = masked is not a number$"),
    (lambda p, v: p.push(0, 1, force=v), r"^force\[1\] = masked is not a number$"),
    (lambda p, v: p.hold(0, 1, position=v), r"^position\[1\] = masked is not a number$"),
])
@pytest.mark.parametrize("masked", [
    lambda: np.ma.array([1.0, 2.0, -1.0], mask=[0, 1, 0]),
    lambda: [1.0, np.ma.masked, -1.0],
])
def test_given_a_masked_element_in_a_plant_vector_then_refused_naming_it_as_the_controller_does(call, message, masked):
    # GIVEN a plant and a vector whose element 1 is masked (numpy would read it as NaN, warning)
    p = astro_core.Plant(seed=0)
    state = lambda: (p.truth().depth, tuple(p.truth().position), tuple(p.truth().velocity), p.time)  # noqa: E731
    before = state()
    # WHEN given THEN ValueError names the element, as Controller.step names a masked count
    # ("gyros[1] = masked is not an integer"), with no numpy warning, and nothing changed
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=message):
            call(p, masked())
    assert state() == before


def test_given_a_masked_array_with_nothing_masked_then_it_is_its_values():
    # GIVEN a masked array with no element masked WHEN a velocity THEN it is set as given
    p = astro_core.Plant(seed=0)
    p.set_velocity(velocity=np.ma.array([0.5, 0.0, 0.0], mask=[0, 0, 0]))
    assert p.truth().velocity[0] == pytest.approx(0.5)


@pytest.mark.parametrize("call", [
    lambda p: p.set_pose(roll=np.ma.masked),
    lambda p: p.step([0] * 8, np.ma.masked),
    lambda p: p.push(np.ma.masked, 1.0, force=[1.0, 0.0, 0.0]),
    lambda p: p.set_pose(roll=np.ma.array(5.0, mask=True)),
    lambda p: p.set_velocity([np.ma.masked_invalid(np.nan), 0.0, 0.0]),
], ids=["set_pose-roll", "step-dt", "push-t_start", "set_pose-0-d", "set_velocity-0-d"])
def test_given_a_masked_single_number_then_refused_naming_it_without_a_warning(call):
    # GIVEN numpy's masked constant where one number is meant WHEN passed THEN a ValueError
    # naming the argument, as for a masked element of a vector, and no numpy warning
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=r"= masked is not a number"):
            call(astro_core.Plant(seed=0))
