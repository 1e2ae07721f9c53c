"""Parameter sets that make no body, states beyond the model, and set_velocity's water
(plant tester, round 3). Each test: GIVEN / WHEN / THEN."""

import astro_core
import pytest

OFF = [0] * 8

#: repro_panic.py: every value in range, the mass matrix singular.
SINGULAR = {"mass_dry_kg": 256.0, "water_carried_kg": 192.0, "cg_x_m": -0.140625, "cb_x_m": -0.140625,
            "cg_z_m": 0.0, "cg_y_m": 0.0, "water_inertia": 0.0, "added_inertia_z": 0.0, "added_mass_y": 40.0,
            "inertia_zz": 8.133196721311476}
#: repro_mass.py: indefinite (negative kinetic energy, reversed torque response).
INDEFINITE = {"inertia_zz": 8.0, "water_inertia": 0.0, "added_inertia_z": 0.0, "added_mass_y": 20.0,
              "cg_x_m": -0.15, "cb_x_m": -0.15, "mass_dry_kg": 260.0, "water_carried_kg": 200.0}
#: repro_div2.py: default masses, yaw inertia about the CG ≈ 1.5 kg m², hardest hold.
STIFF = {"inertia_zz": 8.0, "water_inertia": 0.0, "added_inertia_z": 0.0, "added_mass_y": 20.0,
         "cg_x_m": -0.15, "cb_x_m": -0.15, "net_buoyancy_n": -80.0,
         "hold_stiffness_att": 5000.0, "hold_damping_att": 3000.0,
         "hold_stiffness_pos": 10.0, "hold_damping_pos": 1.0}



@pytest.mark.parametrize("par, inertia", [(SINGULAR, "-0.726"), (INDEFINITE, "-2.350"), (STIFF, "1.475")])
def test_given_inertia_below_the_minimum_about_the_cg_when_run_then_value_error_names_the_parameters(par, inertia):
    # GIVEN a set each of whose values is in range WHEN a run is asked for
    with pytest.raises(ValueError) as e:
        astro_core.run_closed_loop({"duration": 1, "params": par}, seed=0)
    # THEN one line naming the axis, its parameters and the limit (no PanicException)
    msg = str(e.value)
    assert msg.startswith("scenario.params: plant parameters inertia_zz = 8")
    assert f"yaw inertia about the mass centre of {inertia} kg m^2" in msg
    assert "cg_x_m" in msg and "plausible minimum" in msg and "(0.15 m)²" in msg
    assert "\n" not in msg


@pytest.mark.parametrize("par", [SINGULAR, INDEFINITE, STIFF])
def test_given_inertia_below_the_minimum_about_the_cg_when_plant_then_value_error(par):
    with pytest.raises(ValueError, match=r"^params: plant parameters inertia_zz = 8.* yaw inertia about the mass centre"):
        astro_core.Plant(seed=0, params=par)


def test_given_the_defaults_and_the_fitted_set_then_accepted():
    # GIVEN the plant defaults and python/astro/experiments/fitted_params.toml
    from astro.toml_compat import tomllib
    from pathlib import Path
    import astro.experiments
    toml = Path(astro.experiments.__file__).with_name("fitted_params.toml")
    fitted = {k: v["value"] for k, v in tomllib.loads(toml.read_text())["params"].items()}
    assert "inertia_xx" in fitted
    # WHEN built and run THEN accepted
    for par in ({}, fitted):
        astro_core.Plant(seed=0, params=par).advance(OFF, 0.4)
        tr = astro_core.run_closed_loop({"duration": 1, "params": par}, seed=0)
        assert len(tr["t"]) > 0


def test_given_rates_far_beyond_the_model_when_stepped_then_divergence_not_a_reading():
    # GIVEN a diver torque of 30 kN m for 0.05 s, which spins the vehicle past three turns a
    # second while the state stays finite (set_velocity refuses such rates at its door)
    p = astro_core.Plant(seed=0)
    p.push(0.0, 0.05, torque=[3e4, 0, 0])
    # WHEN 0.1 s is flown THEN a divergence names the bounds
    with pytest.raises(ValueError, match=r"the plant state diverged: .*rates.* beyond what the model flies "
                                         r"\(speed 30 m/s, rates 1080 deg/s, 10 m outside the pool\)"):
        p.step(OFF, 0.1)
    # THEN it stays diverged: no reading 2.5e8 ft above the surface
    with pytest.raises(ValueError, match="diverged in an earlier flight"):
        p.sample()
    p.set_pose()
    p.step(OFF, 0.1)


def test_given_a_huge_jet_when_flown_then_divergence_not_a_nan_pitch():
    p = astro_core.Plant(seed=0)
    p.set_pose(x=-4.0)
    p.jet((-5, 0, -1.8288), (1, 0, 0), 1e300)
    with pytest.raises(ValueError, match="diverged"):
        for _ in range(10):
            p.advance(OFF, 0.4)


def test_given_a_spinning_vehicle_when_set_velocity_zero_then_it_comes_to_rest(balanced):
    # GIVEN repro_slosh.py: balanced, spun up about x for 30 s
    p = astro_core.Plant(seed=0, params=balanced)
    p.push(0, 30, torque=(5, 0, 0))
    p.advance(OFF, 30)
    assert abs(p.truth().omega[0]) > 5
    # WHEN set to rest
    p.set_velocity([0, 0, 0], [0, 0, 0])
    # THEN no energy left in the water, and it stays at rest
    assert p.kinetic_energy() == 0.0
    p.advance(OFF, 2.0)
    assert max(abs(w) for w in p.truth().omega) < 1e-3


def test_given_a_fresh_plant_when_set_velocity_then_the_water_turns_with_the_hull(balanced):
    # GIVEN a fresh, balanced plant WHEN given a roll rate
    p = astro_core.Plant(seed=0, params=balanced)
    p.set_velocity([0, 0, 0], [20, 0, 0])
    ke0 = p.kinetic_energy()
    # THEN the energy includes the water turning with it (slosh_inertia 15 kg m^2 at 20 deg/s)
    w = 20 * 3.141592653589793 / 180
    assert ke0 > 0.5 * 15.0 * w * w
    # and with no relative slosh the rate decays only by damping: no sudden drag from still water
    p.advance(OFF, 0.05)
    assert p.truth().omega[0] > 19.5


@pytest.mark.parametrize("direction", [(1e200, 0, 0), (1e-200, 0, 0)])
def test_given_a_very_large_or_small_direction_when_jet_then_it_blows_along_it(direction):
    def vx(d):
        p = astro_core.Plant(seed=0)
        p.set_pose(x=-4.0)
        p.jet((-5, 0, -1.8288), d, 50.0)
        p.advance(OFF, 0.2)
        return p.truth().pool_velocity[0]
    assert vx(direction) == pytest.approx(vx((1, 0, 0)), rel=1e-12)


def test_given_absurd_rates_when_set_velocity_then_value_error():
    p = astro_core.Plant(seed=0)
    with pytest.raises(ValueError, match=r"^omega\[0\] = 100000000(\.0)? deg/s must be finite and within ±1080 deg/s$"):
        p.set_velocity([0, 0, 0], [1e8, 0, 0])
