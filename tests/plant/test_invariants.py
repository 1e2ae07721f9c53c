"""Physical invariants of the simulated vehicle (issue 4)."""

import astro_core

OFF = [0] * 8


def test_given_balanced_vehicle_at_rest_when_run_then_it_stays_at_rest(balanced_plant):
    balanced_plant.advance(OFF, 30.0)
    t = balanced_plant.truth()
    assert abs(t.roll) < 1e-6 and abs(t.pitch) < 1e-6
    assert abs(t.depth - 6.0) < 1e-6
    assert balanced_plant.kinetic_energy() < 1e-12


def test_given_motion_without_thrust_then_kinetic_energy_never_rises_and_decays(balanced_plant):
    balanced_plant.set_velocity(velocity=(0.3, -0.2, 0.1), omega=(20.0, -15.0, 25.0))
    energies = [balanced_plant.kinetic_energy()]
    for _ in range(300):
        balanced_plant.advance(OFF, 0.2)
        energies.append(balanced_plant.kinetic_energy())
    assert all(b <= a + 1e-9 for a, b in zip(energies, energies[1:]))
    assert energies[-1] < 0.05 * energies[0]


def test_given_buoyancy_imbalance_then_it_drifts_the_right_way(balanced):
    for net, sign in [(8.0, -1.0), (-8.0, 1.0)]:
        plant = astro_core.Plant(seed=2, params={**balanced, "net_buoyancy_n": net})
        plant.advance(OFF, 5.0)
        # Depth grows downward: a light vehicle gets shallower.
        assert sign * (plant.truth().depth - 6.0) > 0.1


def test_given_gas_when_pushed_deeper_then_it_keeps_sinking(balanced):
    # Boyle (thesis §5.3): neutral at the trim depth, heavier below it, lighter above.
    plant = astro_core.Plant(seed=2, params={**balanced, "gas_volume_l": 5.0})
    plant.set_pose(depth=9.0)
    plant.advance(OFF, 5.0)
    assert plant.truth().depth > 9.05
    plant.set_pose(depth=3.0)
    plant.advance(OFF, 5.0)
    assert plant.truth().depth < 2.95


def test_given_heavy_vehicle_then_it_rests_on_the_bottom(balanced):
    plant = astro_core.Plant(seed=3, params={**balanced, "net_buoyancy_n": -60.0})
    plant.advance(OFF, 40.0)
    t = plant.truth()
    # 12 ft pool, the octagon's flat 16 in below the gauge centre.
    assert abs(t.depth - (12.0 - 16.0 / 12.0)) < 0.02
    assert max(abs(v) for v in t.pool_velocity) < 1e-3
    # and stays there under a sideways push, without blowing up
    plant.push(plant.time, 2.0, force=(0.0, 30.0, 0.0), frame="pool")
    plant.advance(OFF, 10.0)
    assert abs(plant.truth().depth - (12.0 - 16.0 / 12.0)) < 0.05


def test_given_light_vehicle_then_it_floats_at_the_surface_and_stays(balanced):
    plant = astro_core.Plant(seed=3, params={**balanced, "net_buoyancy_n": 20.0})
    plant.advance(OFF, 120.0)
    d0 = plant.truth().depth
    plant.advance(OFF, 20.0)
    t = plant.truth()
    assert 0.9 < t.depth < 16.0 / 12.0 + 0.05
    assert abs(t.depth - d0) < 0.05


def test_given_thrust_toward_a_wall_then_the_wall_stops_it(balanced):
    plant = astro_core.Plant(seed=4, params=balanced)
    half = plant.params()["pool_length_m"] / 2
    plant.set_pose(x=half - 1.0)
    plant.advance([15, 15, 15, 15, 0, 0, 0, 0], 30.0)
    x = plant.truth().position[0]
    assert half - 0.50 < x < half - 0.40


def test_given_units_out_of_the_water_then_they_push_nothing(balanced):
    # Floating with the hull's top at the surface, the upper X units are in air: a full
    # +x command pushes less than it does submerged.
    def speed(params, depth):
        plant = astro_core.Plant(seed=5, params=params)
        plant.set_pose(depth=depth)
        plant.advance([15, 15, 15, 15, 0, 0, 0, 0], 1.0)
        return plant.truth().velocity[0]

    assert speed(balanced, 0.2) < 0.8 * speed(balanced, 6.0)


def test_given_a_million_physics_steps_of_random_commands_then_no_nan():
    import numpy as np

    rng = np.random.default_rng(0)
    plant = astro_core.Plant(seed=6)
    for _ in range(2500):  # 2500 × 0.4 s at 1 kHz = 10^6 RK4 steps
        r = plant.step([int(v) for v in rng.integers(-15, 16, 8)], 0.4)
        assert all(0 <= c <= 4095 for c in r.gauges + r.gyros)
    t = plant.truth()
    values = [t.roll, t.pitch, t.yaw, t.depth, *t.position, *t.velocity, *t.omega]
    assert all(np.isfinite(values))
    assert plant.time > 999.9


def test_given_tank_option_then_a_heavy_vehicle_sinks_to_40_ft(balanced):
    plant = astro_core.Plant(seed=3, params={**balanced, "net_buoyancy_n": -60.0, "pool_depth_ft": 40.0})
    plant.advance(OFF, 90.0)
    assert abs(plant.truth().depth - (40.0 - 16.0 / 12.0)) < 0.05


def test_given_side_jet_then_vehicle_drifts_along_it_and_turns(balanced):
    plant = astro_core.Plant(seed=3, params=balanced)
    half_w = plant.params()["pool_width_m"] / 2
    plant.set_pose(y=half_w - 1.5)
    plant.jet((0.0, half_w, -1.83), (0.0, -1.0, 0.0), 15.0, radius=3.0)
    plant.advance(OFF, 5.0)
    t = plant.truth()
    assert t.pool_velocity[1] < -0.05  # pushed away from the wall
    assert max(abs(w) for w in t.omega) > 0.1  # and twisted: the flow hits off-centre
