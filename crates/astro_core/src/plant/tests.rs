//! Plant-level physical invariants (GIVEN / WHEN / THEN).

use super::*;

fn balanced() -> Params {
    let mut p = Params::default();
    p.cg_x_m = p.cb_x_m;
    p.cg_y_m = p.cb_y_m;
    p.cg_z_m = p.cb_z_m;
    p.net_buoyancy_n = 0.0;
    p.gas_volume_l = 0.0;
    p
}

const OFF: [i8; 8] = [0; 8];

#[test]
fn given_balanced_vehicle_at_rest_when_run_then_it_stays_at_rest() {
    let mut plant = Plant::new(balanced(), 1);
    plant.advance(&OFF, 20.0).unwrap();
    let t = plant.truth();
    assert!(t.roll.abs() < 1e-6 && t.pitch.abs() < 1e-6, "{t:?}");
    assert!((t.depth - 6.0).abs() < 1e-6, "{t:?}");
    assert!(plant.kinetic_energy() < 1e-12);
}

#[test]
fn given_props_spinning_when_placed_at_rest_then_it_stays_as_a_fresh_plant_does() {
    // GIVEN a balanced vehicle flown at full thrust for 4 s, then placed again
    let (mut flown, mut fresh) = (Plant::new(balanced(), 1), Plant::new(balanced(), 1));
    flown.advance(&[15; 8], 4.0).unwrap();
    flown.set_pose(0.0, 0.0, 0.0, 6.0, 0.0, 0.0);
    fresh.set_pose(0.0, 0.0, 0.0, 6.0, 0.0, 0.0);
    // WHEN both coast with the thrusters off
    flown.advance(&OFF, 0.5).unwrap();
    fresh.advance(&OFF, 0.5).unwrap();
    // THEN the placed one is at rest like the fresh one: its props stopped too
    let (a, b) = (flown.truth(), fresh.truth());
    assert_eq!(a.pool_velocity_mps, b.pool_velocity_mps);
    assert_eq!(a.omega_dps, b.omega_dps);
    assert!(flown.kinetic_energy() < 1e-12, "{}", flown.kinetic_energy());
}

#[test]
fn given_spinning_vehicle_without_thrust_then_kinetic_energy_only_decays() {
    let mut plant = Plant::new(balanced(), 1);
    plant.set_velocity([0.3, -0.2, 0.1], [20.0, -15.0, 25.0]);
    let mut last = plant.kinetic_energy();
    let first = last;
    for _ in 0..600 {
        plant.advance(&OFF, 0.1).unwrap();
        let e = plant.kinetic_energy();
        assert!(e <= last + 1e-9, "energy rose {last} -> {e}");
        last = e;
    }
    assert!(last < 0.05 * first);
}

#[test]
fn given_positive_net_buoyancy_then_it_rises_and_negative_then_it_sinks() {
    for (nb, sign) in [(10.0, 1.0), (-10.0, -1.0)] {
        let mut p = balanced();
        p.net_buoyancy_n = nb;
        let mut plant = Plant::new(p, 2);
        plant.advance(&OFF, 5.0).unwrap();
        let dz = -(plant.truth().depth - 6.0);
        assert!(dz * sign > 0.05, "net {nb}: rose {dz} ft");
    }
}

#[test]
fn given_gas_when_deeper_then_net_buoyancy_falls() {
    // Boyle (thesis §5.3): trimmed neutral at 6 ft, heavier below it.
    let mut p = balanced();
    p.gas_volume_l = 5.0;
    let mut plant = Plant::new(p, 2);
    plant.set_pose(0.0, 0.0, 0.0, 9.0, 0.0, 0.0);
    plant.advance(&OFF, 5.0).unwrap();
    assert!(plant.truth().depth > 9.05);
}

#[test]
fn given_heavy_vehicle_then_it_comes_to_rest_on_the_bottom() {
    let mut p = balanced();
    p.net_buoyancy_n = -60.0;
    let mut plant = Plant::new(p.clone(), 3);
    plant.advance(&OFF, 40.0).unwrap();
    let t = plant.truth();
    let bottom_ft = p.pool_depth_ft;
    // The octagon rests on its bottom flat, half the 32 in section below the origin.
    let half_ft = 16.0 / 12.0;
    assert!((t.depth - (bottom_ft - half_ft)).abs() < 0.02, "{t:?}");
    assert!(t.pool_velocity_mps.iter().all(|v| v.abs() < 1e-3), "{t:?}");
}

#[test]
fn given_light_vehicle_then_it_floats_at_the_surface() {
    let mut p = balanced();
    p.net_buoyancy_n = 20.0;
    let mut plant = Plant::new(p, 3);
    plant.advance(&OFF, 120.0).unwrap();
    let t = plant.truth();
    // Afloat: the top of the hull (16 in above the origin) at the surface, not above it.
    assert!(t.depth > 0.9 && t.depth < 16.0 / 12.0 + 0.05, "{t:?}");
    assert!(t.pool_velocity_mps[2].abs() < 0.01, "{t:?}");
}

#[test]
fn given_wall_ahead_when_thrusting_forward_then_it_stops_at_the_wall() {
    let mut plant = Plant::new(balanced(), 4);
    let half = plant.params().pool_length_m / 2.0;
    plant.set_pose(0.0, 0.0, 0.0, 6.0, half - 1.0, 0.0);
    plant.advance(&[15, 15, 15, 15, 0, 0, 0, 0], 30.0).unwrap();
    let x = plant.truth().position_m[0];
    assert!(x < half - 0.40 && x > half - 0.50, "x = {x}");
}

#[test]
fn given_same_seed_and_calls_then_same_readings_and_different_seed_differs() {
    let run = |seed| {
        let mut plant = Plant::new(Params::default(), seed);
        (0..50).map(|i| plant.step(&[(i % 31 - 15) as i8, 3, -4, 5, 6, -7, 8, 9], 0.4).unwrap()).collect::<Vec<_>>()
    };
    assert_eq!(run(7), run(7));
    assert_ne!(run(7), run(8));
}

#[test]
fn given_bad_motor_or_dt_then_error_names_it() {
    let mut plant = Plant::new(Params::default(), 0);
    let e = plant.step(&[0, 0, 16, 0, 0, 0, 0, 0], 0.1).unwrap_err();
    assert!(e.to_string().contains("motors[2]") && e.to_string().contains("LPX"));
    assert!(plant.step(&OFF, f64::NAN).is_err());
    assert!(plant.step(&OFF, 0.0).is_err());
}

#[test]
fn given_hold_at_45_roll_then_vehicle_goes_there() {
    let mut plant = Plant::new(Params::default(), 0);
    plant.add_hold(Hold::at_degrees(0.0, 30.0, 45.0, 0.0, None));
    plant.advance(&OFF, 20.0).unwrap();
    let t = plant.truth();
    assert!((t.roll - 45.0).abs() < 1.0 && t.pitch.abs() < 1.0, "{t:?}");
}

#[test]
fn given_leak_then_bit_sets_at_its_time() {
    let mut plant = Plant::new(Params::default(), 0);
    plant.add_leak(1.0, LeakBox::Camera);
    assert_eq!(plant.leak_bits(), 0);
    plant.advance(&OFF, 1.5).unwrap();
    assert_eq!(plant.leak_bits(), 0x02);
}

#[test]
fn given_flights_then_the_clock_is_the_sum_of_their_durations_not_of_the_sub_steps() {
    // GIVEN fresh plants WHEN flown 2 s, 3600 s, and 0.4 s ten times
    let mut p = Plant::new(Params::default(), 0);
    p.advance(&OFF, 2.0).unwrap();
    // THEN the clock reads the time flown (it read 1.9999999999998905 and 3600.000000274667)
    assert_eq!(p.time(), 2.0);
    let mut p = Plant::new(Params::default(), 0);
    p.advance(&OFF, 3600.0).unwrap();
    assert_eq!(p.time(), 3600.0);
    let mut p = Plant::new(Params::default(), 0);
    for _ in 0..10 {
        p.advance(&OFF, 0.4).unwrap();
    }
    assert_eq!(p.time(), 4.0);
    // AND a run's worth of runner cycles (actuation delay + rest of the period) keeps k × period
    let mut p = Plant::new(Params::default(), 0);
    for k in 1..=500 {
        p.advance_pair((&OFF, 0.015), (&OFF, 0.02 - 0.015)).unwrap();
        assert!((p.time() - k as f64 * 0.02).abs() <= TIME_TOL_S * 1e-3, "cycle {k}: {}", p.time());
    }
}

#[test]
fn given_leak_due_at_the_end_of_a_flight_then_its_bit_is_set_there_and_water_only_after() {
    // GIVEN a leak due at 2 s WHEN flown to 2 s THEN its bit is set, and no water yet
    let (mut a, mut b) = (Plant::new(balanced(), 0), Plant::new(balanced(), 0));
    a.add_leak(2.0, LeakBox::Camera);
    a.advance(&OFF, 2.0).unwrap();
    b.advance(&OFF, 2.0).unwrap();
    assert_eq!(a.leak_bits(), 0x02);
    assert_eq!(a.truth(), b.truth());
    // AND a step later the water has weighed on it
    a.advance(&OFF, 0.01).unwrap();
    b.advance(&OFF, 0.01).unwrap();
    assert!(a.truth().depth > b.truth().depth);
}

#[test]
fn given_random_commands_for_many_steps_then_state_stays_finite() {
    // 10^5 physics steps here (debug build); the 10^6 run is in tests/plant via the runner.
    let mut plant = Plant::new(Params::default(), 9);
    let mut x: u64 = 12345;
    for _ in 0..100 {
        let mut m = [0i8; 8];
        for v in &mut m {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *v = ((x >> 33) % 31) as i8 - 15;
        }
        plant.step(&m, 1.0).unwrap();
    }
    let t = plant.truth();
    assert!(t.roll.is_finite() && t.depth.is_finite() && t.omega_dps.iter().all(|w| w.is_finite()));
}

#[test]
fn given_free_flight_then_fast_path_matches_general_path() {
    let mut a = Plant::new(Params::default(), 3);
    let mut b = Plant::new(Params::default(), 3);
    b.general_only = true;
    for p in [&mut a, &mut b] {
        p.set_velocity([0.2, -0.1, 0.05], [10.0, -8.0, 5.0]);
        p.advance(&[5, -3, 2, 7, -6, 4, 9, -2], 2.0).unwrap();
        p.advance(&[-15, 15, 0, 3, 0, 0, -9, 12], 2.0).unwrap();
    }
    let (ta, tb) = (a.truth(), b.truth());
    for (x, y) in [(ta.roll, tb.roll), (ta.pitch, tb.pitch), (ta.yaw, tb.yaw), (ta.depth, tb.depth)] {
        assert!((x - y).abs() < 1e-9, "{x} vs {y}");
    }
    // it did move (any axis: the fitted roll damping can leave roll itself near level)
    assert!(ta.roll.abs() + ta.pitch.abs() + ta.yaw.abs() > 1.0, "{ta:?}");
}

/// A plant flown through a mix of free flight, shallow water, contact, holds, pushes, jets
/// and a leak, with the sub-step loop compiled for AVX2 + FMA (`fma`) or the portable one.
fn fly_mixed(fma: bool) -> Vec<u64> {
    let mut p = Plant::new(Params::default(), 11);
    p.fma = fma && p.fma;
    p.set_velocity([0.2, -0.1, 0.05], [10.0, -8.0, 5.0]);
    p.add_push(Push { t_start: 1.0, duration: 0.5, force: Vector3::new(5.0, -3.0, 2.0), torque: Vector3::new(1.0, 2.0, -1.0), pool_frame: true });
    p.add_random_push(2.0, 0.3, 10.0, 5.0);
    p.add_jet(Jet { pos: Vector3::new(0.0, 2.0, -1.5), dir: -Vector3::y(), strength_n: 15.0, radius_m: 2.0, gust: 0.3, t_start: 0.0, t_end: 4.0 });
    p.add_leak(3.0, LeakBox::Battery);
    p.add_hold(Hold::at_degrees(5.0, 1.0, 20.0, 0.0, None));
    let mut out = Vec::new();
    let mut x: u64 = 777;
    for k in 0..40 {
        let mut m = [0i8; 8];
        for v in &mut m {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *v = ((x >> 33) % 31) as i8 - 15;
        }
        if k == 20 {
            // Up to the surface, then down onto the bottom.
            p.set_pose(10.0, -5.0, 30.0, 0.3, 0.5, -0.2);
        }
        if k == 30 {
            p.set_pose(-5.0, 8.0, 0.0, 11.2, 0.0, 0.0);
        }
        let r = p.step(&m, if k % 2 == 0 { 0.3 } else { 0.1 }).unwrap();
        let t = p.truth();
        out.extend(r.gauges.iter().chain(&r.gyros).map(|&c| u64::from(c)));
        out.extend([t.roll, t.pitch, t.yaw, t.depth].iter().chain(&t.position_m).chain(&t.velocity_mps).map(|v| v.to_bits()));
    }
    out
}

#[test]
fn given_fused_sub_steps_then_same_bits_as_the_portable_loop() {
    // The portable loop's fused multiply-adds are the library's correctly rounded `fma`
    // (software where the CPU has none), so both loops must agree to the bit.
    let (a, b) = (fly_mixed(true), fly_mixed(false));
    assert_eq!(a.len(), b.len());
    assert!(a == b, "fused and portable sub-step loops differ");
}

#[test]
fn given_two_stretches_then_advance_pair_is_the_two_advances_bit_for_bit() {
    let fly = |pair: bool| {
        let mut p = Plant::new(Params::default(), 4);
        p.set_velocity([0.1, 0.0, -0.05], [5.0, -3.0, 2.0]);
        let (a, b) = ([5, -3, 2, 7, -6, 4, 9, -2], [-15, 15, 0, 3, 0, 0, -9, 12]);
        for (d1, d2) in [(0.3, 0.1), (0.015, 0.005), (0.0007, 0.0123)] {
            if pair {
                p.advance_pair((&a, d1), (&b, d2)).unwrap();
            } else {
                p.advance(&a, d1).unwrap();
                p.advance(&b, d2).unwrap();
            }
        }
        let t = p.truth();
        [t.roll, t.pitch, t.yaw, t.depth, t.t].map(f64::to_bits)
    };
    assert_eq!(fly(true), fly(false));
}

#[test]
fn given_absurd_velocity_when_advancing_then_divergence_is_reported_and_persists_until_set_pose() {
    let mut plant = Plant::new(Params::default(), 1);
    plant.advance(&OFF, 0.4).unwrap();
    plant.set_velocity([1e5, 0.0, 0.0], [0.0; 3]);
    let e = plant.advance(&OFF, 0.4).unwrap_err();
    let PlantError::Diverged(ref d) = e else { panic!("{e:?}") };
    assert!((d.from - 0.4).abs() < 1e-9 && (d.to - 0.8).abs() < 1e-9, "{e}");
    assert!(d.what.contains(&"velocity"), "{e}");
    assert!(e.to_string().contains("t = 0.400 s to t = 0.800 s"), "{e}");
    // Still diverged: no flight, until the vehicle is placed again.
    let again = plant.step(&OFF, 0.4).unwrap_err();
    assert!(matches!(&again, PlantError::StillDiverged(d) if (d.to - 0.8).abs() < 1e-9), "{again:?}");
    assert!(again.to_string().contains("earlier flight"), "{again}");
    assert_eq!(plant.check_state(), Err(again));
    assert!((plant.time() - 0.8).abs() < 1e-9);
    plant.set_pose(0.0, 0.0, 0.0, 6.0, 0.0, 0.0);
    plant.step(&OFF, 0.4).unwrap();
    assert!(plant.check_state().is_ok());
}

#[test]
fn given_position_in_a_wall_or_the_bottom_then_check_position_names_it_and_its_range() {
    let plant = Plant::new(Params::default(), 1);
    let lim = plant.position_limits();
    assert!((lim.margin_m - 16.0 * params::INCH).abs() < 1e-12);
    assert!((lim.depth_ft - (12.0 - 16.0 / 12.0)).abs() < 1e-9);
    assert!(plant.check_position("", lim.depth_ft, lim.x_m, -lim.y_m).is_ok());
    assert!(plant.check_position("", -3.0, 0.0, 0.0).is_ok(), "above the surface is modelled");
    let e = plant.check_position("s.", 6.0, 12.0, 0.0).unwrap_err().to_string();
    assert!(e.starts_with("s.x = 12 m is outside the pool: x must be in -11.023..11.023 m"), "{e}");
    let e = plant.check_position("", 20.0, 0.0, 0.0).unwrap_err().to_string();
    assert!(e.starts_with("depth = 20 ft is outside the pool: depth must be at most 10.666 ft"), "{e}");
    let e = plant.check_position("", 6.0, 0.0, f64::NAN).unwrap_err().to_string();
    assert!(e.contains("y = NaN m must be finite"), "{e}");
}

/// The limit a message prints ("… must be at most 10.166 ft", "… must be in -a..b m").
fn printed_limits(e: &str) -> Vec<f64> {
    let tail = e.split("at this attitude ").nth(1).expect(e);
    let nums = tail.split(" (").next().unwrap().rsplit(' ').nth(1).unwrap();
    nums.split("..").map(|v| v.parse().expect(v)).collect()
}

#[test]
fn given_tilted_pose_with_hull_corners_in_the_bottom_then_check_pose_refuses_it_and_its_printed_limit_is_allowed() {
    let plant = Plant::new(Params::default(), 1);
    // GIVEN the tester's pose: inside the box, but at 45° pitch a corner is 0.182 m down in it
    // WHEN checked as a placed pose THEN refused, naming depth, attitude, overlap and limit
    let e = plant.check_pose("", 0.0, 45.0, 0.0, 10.666, 0.0, 0.0).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "depth = 10.666 ft at roll 0°, pitch 45°, yaw 0° puts the hull 0.182 m into the bottom: \
             at this attitude depth must be at most 10.073 ft"
        ),
        "{e}"
    );
    assert!(plant.check_position("", 10.666, 0.0, 0.0).is_ok(), "the box (holds) is unchanged");
    // AND every printed limit is allowed, for the bottom and the walls at several attitudes
    for (att, d, x, y) in [
        ([0.0, 45.0, 0.0], 10.666, 0.0, 0.0),
        ([45.0, 45.0, 0.0], 10.6, 0.0, 0.0),
        ([30.0, 35.0, 0.0], 10.6, 0.0, 0.0),
        ([0.0, 0.0, 45.0], 6.0, 11.023, 0.0),
        ([0.0, 0.0, 45.0], 6.0, -11.023, 0.0),
        ([22.5, 0.0, 0.0], 6.0, 0.0, 5.593),
        ([10.0, 20.0, 30.0], 6.0, 0.0, -5.593),
    ] {
        let [r, p, yw] = att;
        let e = plant.check_pose("", r, p, yw, d, x, y).unwrap_err().to_string();
        let lim = printed_limits(&e);
        let ok = match (e.split(' ').next().unwrap(), lim.as_slice()) {
            ("depth", [hi]) => plant.check_pose("", r, p, yw, *hi, x, y),
            ("x", [lo, hi]) => plant.check_pose("", r, p, yw, d, *lo, y).and(plant.check_pose("", r, p, yw, d, *hi, y)),
            ("y", [lo, hi]) => plant.check_pose("", r, p, yw, d, x, *lo).and(plant.check_pose("", r, p, yw, d, x, *hi)),
            _ => panic!("{e}"),
        };
        assert!(ok.is_ok(), "{e}: {ok:?}");
    }
    // AND a level vehicle at the box's depth limit (resting on its flat) is allowed
    let lim = plant.position_limits();
    assert!(plant.check_pose("", 0.0, 0.0, 0.0, lim.depth_ft, 0.0, lim.y_m).is_ok());
    // (and at the box's x limit when turned side-on to that wall; end-on the hull's half
    // length, 16.75 in, is more than the 16 in across its flats)
    assert!(plant.check_pose("", 0.0, 0.0, 90.0, lim.depth_ft, lim.x_m, 0.0).is_ok());
    assert!(plant.check_pose("", 0.0, 0.0, 0.0, 6.0, lim.x_m, 0.0).is_err());
    assert!(plant.check_pose("", 45.0, 0.0, 90.0, lim.depth_ft, 0.0, 0.0).is_ok(), "rolled 45°: on a flat");
    // AND non-finite angles are named
    let e = plant.check_pose("s.", f64::NAN, 0.0, 0.0, 6.0, 0.0, 0.0).unwrap_err().to_string();
    assert_eq!(e, "s.roll = NaN must be finite");
}

#[test]
fn given_a_range_the_attitude_narrows_then_the_message_explains_that_number() {
    let plant = Plant::new(Params::default(), 1);
    // GIVEN the tester's pose: far out, at an attitude whose x range is narrower than the box's
    let e = plant.check_pose("", 0.0, 10.0, 200.0, 6.0, -12.0, 0.0).unwrap_err().to_string();
    // THEN the bracket gives the hull's reach toward that wall there and the 1 mm allowance
    // (not the box's least half-width), and they make the printed limit
    let want = "x = -12 m is outside the pool: x must be in -10.870..10.870 m at this attitude (at roll 0°, \
                pitch 10°, yaw 200° the hull reaches 0.560 m from the body origin toward the wall at x = -11.43 m, \
                and a placed pose may be 0.001 m into it)";
    assert_eq!(e, want);
    // AND a depth the attitude narrows gives the lowest corner
    let e = plant.check_pose("", 0.0, 45.0, 0.0, 30.0, 0.0, 0.0).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "depth = 30 ft is outside the pool: depth must be at most 10.073 ft at this attitude (at roll 0°, \
             pitch 45°, yaw 0° the hull's lowest corner is 0.588 m below the body origin, and a placed pose may be \
             0.001 m into the bottom at 12 ft;"
        ),
        "{e}"
    );
    // AND where the box's limit holds (side-on), its own explanation stays
    let e = plant.check_pose("", 0.0, 0.0, 90.0, 6.0, 12.0, 0.0).unwrap_err().to_string();
    assert!(e.ends_with("m is outside the pool: x must be in -11.023..11.023 m (the hull's least half-width, 0.406 m, \
                         from the walls at x = ±11.43 m; closer, the hull is in the wall at any attitude)"), "{e}");
}

#[test]
fn given_hold_position_outside_the_box_then_the_message_is_in_metres_as_given() {
    let plant = Plant::new(Params::default(), 1);
    // GIVEN a hold position given as z in m, 0.1 mm below the box
    let e = plant.check_hold_position("", &Vector3::new(0.0, 0.0, -3.2513)).unwrap_err().to_string();
    // THEN the message is in m, as written, its limit rounded inward (and that limit accepted)
    assert!(e.starts_with("position = (0, 0, -3.2513) m is outside the pool: z must be at least -3.251 m (z up"), "{e}");
    assert!(plant.check_hold_position("", &Vector3::new(0.0, 0.0, -3.251)).is_ok());
    let e = plant.check_hold_position("h.", &Vector3::new(0.0, 5.6, -1.0)).unwrap_err().to_string();
    assert!(e.starts_with("h.position = (0, 5.6, -1) m is outside the pool: y must be in -5.593..5.593 m"), "{e}");
}

#[test]
fn given_pose_at_its_attitude_limit_then_the_vehicle_is_not_thrown() {
    // GIVEN a heavy vehicle placed at 45° pitch at the deepest depth check_pose allows there
    let mut plant = Plant::new(Params { net_buoyancy_n: -60.0, ..Params::default() }, 1);
    let e = plant.check_pose("", 0.0, 45.0, 0.0, 10.666, 0.0, 0.0).unwrap_err().to_string();
    let d = printed_limits(&e)[0];
    plant.check_pose("", 0.0, 45.0, 0.0, d, 0.0, 0.0).unwrap();
    plant.set_pose(0.0, 45.0, 0.0, d, 0.0, 0.0);
    // WHEN it flies 4 s with the thrusters off
    let mut least = f64::MAX;
    for _ in 0..400 {
        plant.advance(&OFF, 0.01).unwrap();
        least = least.min(plant.truth().depth);
    }
    // THEN it settles on the bottom instead of shooting up (from 10.666 ft it reached 0.45 ft)
    assert!(least > d - 0.2, "rose to {least} ft from {d} ft");
}

// --- review round 3 (plant tester) ---

/// The set of the tester's repro_panic.py: each value in range, M singular.
fn singular_params() -> Params {
    Params::default()
        .with_overrides([
            ("mass_dry_kg", 256.0), ("water_carried_kg", 192.0), ("cg_x_m", -0.140625),
            ("cb_x_m", -0.140625), ("cg_z_m", 0.0), ("cg_y_m", 0.0), ("water_inertia", 0.0),
            ("added_inertia_z", 0.0), ("added_mass_y", 40.0), ("inertia_zz", 8.133196721311476),
        ])
        .unwrap()
}

#[test]
fn given_in_range_params_with_a_singular_mass_matrix_when_built_then_an_error_not_a_panic() {
    // GIVEN the singular set WHEN checked THEN the error names the axis, its parameters, the limit
    let e = Plant::try_new(singular_params(), 0).map(|_| ()).unwrap_err().to_string();
    assert!(e.starts_with("plant parameters inertia_zz = 8.133196721311476 and water_inertia = 0 kg m^2 give a yaw inertia about the mass centre of"), "{e}");
    assert!(e.contains("cg_x_m") && e.contains("plausible minimum 10.080 kg m^2"), "{e}");
    assert!(!e.contains('\n'), "{e}");
    // WHEN built unchecked THEN no panic: the first flight reports a divergence
    let mut p = Plant::new(singular_params(), 0);
    assert!(matches!(p.advance(&OFF, 0.1), Err(PlantError::Diverged(_))));
    // WHEN run THEN the runner names scenario.params
    let s = runner::Scenario { params: singular_params(), ..runner::Scenario::default() };
    let e = runner::run(&s, 0).unwrap_err().to_string();
    assert!(e.starts_with("scenario.params: plant parameters inertia_zz"), "{e}");
}

#[test]
fn given_inertia_below_the_parallel_axis_minimum_then_refused_and_defaults_accepted() {
    // GIVEN repro_mass.py's set (indefinite M: negative kinetic energy) THEN refused
    let p = Params::default()
        .with_overrides([
            ("inertia_zz", 8.0), ("water_inertia", 0.0), ("added_inertia_z", 0.0), ("added_mass_y", 20.0),
            ("cg_x_m", -0.15), ("cb_x_m", -0.15), ("mass_dry_kg", 260.0), ("water_carried_kg", 200.0),
        ])
        .unwrap();
    assert!(p.check().unwrap_err().to_string().contains("yaw inertia about the mass centre"));
    // GIVEN repro_div2.py's (default masses, yaw ≈ 1.5 kg m^2 about the CG) THEN refused
    let p = Params::default()
        .with_overrides([("inertia_zz", 8.0), ("water_inertia", 0.0), ("cg_x_m", -0.15), ("cb_x_m", -0.15)])
        .unwrap();
    let e = p.check().unwrap_err().to_string();
    assert!(e.contains("yaw inertia about the mass centre of 1.475 kg m^2"), "{e}");
    // GIVEN the defaults (= the fitted set) THEN accepted, every axis with room
    Params::default().check().unwrap();
    // GIVEN a roll shortfall THEN the message names the roll parameters
    let p = Params::default().with_overrides([("inertia_xx", 8.0), ("water_inertia", 0.0), ("mass_dry_kg", 260.0), ("water_carried_kg", 200.0)]).unwrap();
    assert!(p.check().unwrap_err().to_string().starts_with("plant parameters inertia_xx = 8 and water_inertia = 0"));
}

#[test]
fn given_every_accepted_set_at_its_extremes_then_the_mass_matrix_is_positive_definite() {
    // GIVEN the corners of the mass, offset and inertia ranges that pass the check
    // THEN M (with the least added mass and inertia) is positive definite: kinetic energy > 0.
    let mut n = 0;
    for &md in &[120.0, 260.0] {
        for &mw in &[40.0, 200.0] {
            for &x in &[-0.15, 0.05] {
                for &z in &[-0.03, 0.0] {
                    for &i in &[8.0, 12.0, 40.0] {
                        for &wi in &[0.0, 20.0] {
                            let p = Params::default().with_overrides([
                                ("mass_dry_kg", md), ("water_carried_kg", mw), ("cg_x_m", x), ("cb_x_m", x),
                                ("cg_z_m", z), ("cb_z_m", -0.02), ("cg_y_m", 0.01), ("cb_y_m", -0.01),
                                ("inertia_xx", i), ("inertia_yy", i), ("inertia_zz", i), ("water_inertia", wi),
                                ("added_inertia_x", 0.0), ("added_inertia_y", 0.0), ("added_inertia_z", 0.0),
                                ("added_mass_x", 20.0), ("added_mass_y", 20.0), ("added_mass_z", 20.0),
                            ]).unwrap();
                            if p.check().is_ok() {
                                n += 1;
                                let m = rigid_body::BodyModel::new(&p).m;
                                assert!(m.cholesky().is_some(), "{p:?}");
                                let ev = m.symmetric_eigen().eigenvalues.min();
                                assert!(ev > 1.0, "least eigenvalue {ev} of M for {p:?}");
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(n > 50, "only {n} sets accepted");
}

#[test]
fn given_a_finite_state_far_beyond_the_model_when_flown_then_it_is_a_divergence() {
    // GIVEN repro_explode.py: rates of 1e8 deg/s, one microsecond
    let mut p = Plant::new(Params::default(), 0);
    p.set_velocity([0.0; 3], [1e8; 3]);
    let e = p.advance(&OFF, 1e-6).unwrap_err();
    let PlantError::Diverged(ref d) = e else { panic!("{e:?}") };
    assert!(d.beyond && d.what.contains(&"rates"), "{e}");
    assert!(e.to_string().starts_with("the plant state diverged: velocity, rates, position beyond what the model flies (speed 30 m/s, rates 1080 deg/s, 10 m outside the pool) after flying from t = 0.000 s"), "{e}");
    // THEN it stays diverged until placed again
    assert!(matches!(p.advance(&OFF, 0.1), Err(PlantError::StillDiverged(_))));
    // GIVEN a speed just past the bound THEN velocity is named; just under THEN it flies
    let mut p = Plant::new(Params::default(), 0);
    p.set_velocity([30.5, 0.0, 0.0], [0.0; 3]);
    assert!(matches!(p.advance(&OFF, 1e-3), Err(PlantError::Diverged(d)) if d.what == vec!["velocity"]));
    let mut p = Plant::new(Params::default(), 0);
    p.set_velocity([0.0, 0.0, 5.0], [0.0, 0.0, 200.0]);
    p.advance(&OFF, 1e-3).unwrap();
    // GIVEN a huge jet (1e300 N) THEN a divergence, not a NaN pitch later
    let mut p = Plant::new(Params::default(), 0);
    p.add_jet(pool::Jet { pos: Vector3::new(-5.0, 0.0, -1.8), dir: Vector3::x(), strength_n: 1e300, radius_m: 2.0, gust: 0.0, t_start: 0.0, t_end: f64::INFINITY });
    assert!(matches!(p.advance(&OFF, 0.4), Err(PlantError::Diverged(_))));
}

#[test]
fn given_velocities_from_outside_then_check_velocity_refuses_the_absurd() {
    let p = Plant::new(Params::default(), 0);
    p.check_velocity("", [1.0, 0.0, 0.0], [10.0, 0.0, -90.0]).unwrap();
    let e = p.check_velocity("", [0.0; 3], [1e8, 0.0, 0.0]).unwrap_err().to_string();
    assert_eq!(e, "omega[0] = 100000000 deg/s must be finite and within ±1080 deg/s");
    let e = p.check_velocity("scenario.x.", [40.0, 0.0, 0.0], [0.0; 3]).unwrap_err().to_string();
    assert!(e.starts_with("scenario.x.velocity = (40, 0, 0) m/s must be finite"), "{e}");
    assert!(p.check_velocity("", [f64::NAN, 0.0, 0.0], [0.0; 3]).is_err());
    assert!(p.check_velocity("", [0.0; 3], [0.0, f64::INFINITY, 0.0]).is_err());
}

#[test]
fn given_a_spinning_vehicle_when_set_velocity_zero_then_it_and_its_water_are_at_rest() {
    // GIVEN a balanced vehicle spun up about x (the slosh water spins too)
    let p0 = Params::default()
        .with_overrides([("net_buoyancy_n", 0.0), ("cg_x_m", -0.05), ("cg_y_m", 0.0), ("cg_z_m", 0.0), ("cb_x_m", -0.05), ("gas_volume_l", 0.0)])
        .unwrap();
    let mut p = Plant::new(p0, 0);
    p.set_velocity([0.0; 3], [20.0, 0.0, 0.0]);
    // THEN set_velocity set the water turning with the hull: no relative slosh
    assert_eq!(p.state.slosh, p.state.w());
    p.advance(&OFF, 5.0).unwrap();
    // WHEN set to rest THEN no kinetic energy and no motion 2 s later
    p.set_velocity([0.0; 3], [0.0; 3]);
    assert_eq!(p.kinetic_energy(), 0.0);
    p.advance(&OFF, 2.0).unwrap();
    assert!(p.truth().omega_dps[0].abs() < 1e-3, "{:?}", p.truth().omega_dps);
}
