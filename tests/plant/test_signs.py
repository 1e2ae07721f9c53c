"""Table 2.1.1 in the SPEC §2 frame: each row's thrusters move the commanded axis the
commanded way (x forward, y port, z up; +roll lowers starboard, +pitch lowers the nose)."""

import astro_core
import pytest

F, R = 15, -15
# Motor order LSX USX LPX UPX LY UY SZ PZ; "forward" units +15, "reverse" units −15.
ROWS = {
    "+X": [F, F, F, F, 0, 0, 0, 0],
    "+Y": [0, 0, 0, 0, F, F, 0, 0],
    "+Z": [0, 0, 0, 0, 0, 0, F, F],
    "+Roll": [0, 0, 0, 0, F, R, R, F],  # LY, PZ forward; UY, SZ reverse
    "+Pitch": [R, F, R, F, 0, 0, 0, 0],  # UPX, USX forward; LPX, LSX reverse
    "+Yaw": [F, F, R, R, 0, 0, 0, 0],  # USX, LSX forward; UPX, LPX reverse
}
AXIS = {"X": ("velocity", 0), "Y": ("velocity", 1), "Z": ("velocity", 2),
        "Roll": ("omega", 0), "Pitch": ("omega", 1), "Yaw": ("omega", 2)}


@pytest.mark.parametrize("sign", [1, -1], ids=["+", "-"])
@pytest.mark.parametrize("row", list(ROWS))
def test_given_table_2_1_1_row_when_fired_then_commanded_axis_moves_that_way(row, sign, balanced):
    plant = astro_core.Plant(seed=0, params=balanced)
    cmd = [sign * m for m in ROWS[row]]
    plant.advance(cmd, 1.5)
    field, i = AXIS[row[1:]]
    vals = getattr(plant.truth(), field)
    assert sign * vals[i] > (0.02 if field == "velocity" else 1.0), (row, sign, vals)
    # the commanded axis dominates its kind (the offsets of §5.2 add only side effects)
    assert abs(vals[i]) == max(abs(v) for v in vals), (row, sign, vals)


def test_given_positive_roll_then_starboard_gauge_is_deeper(balanced):
    # SPEC §2: gauge 1 is starboard-front, gauge 2 port-front; +roll lowers starboard.
    p = {**balanced, "gauge_noise_common": 0.0, "gauge_noise_indep": 0.0, "gauge_spike_prob": 0.0,
         "gauge_drift_rate": 0.0}
    plant = astro_core.Plant(seed=0, params=p)
    plant.set_pose(roll=20.0)
    g = plant.sample().gauges
    assert g[0] - p.get("gauge_offset_1", 2048) > g[1] - 2051
    plant.set_pose(pitch=20.0)
    g = plant.sample().gauges
    # +pitch lowers the nose: the front pair (1, 2) is deeper than the back pair (3, 4)
    assert (g[0] - 2048 + g[1] - 2051) > (g[2] - 2046 + g[3] - 2050)


def test_given_x_command_then_it_also_pitches_and_y_command_then_it_also_yaws():
    # Thesis §5.2: "a y-translation resulted in a combined translation and yaw rotation,
    # while a commanded x-translation resulted in a combined translation and pitch rotation".
    # The trimmed vehicle drifts a little at rest (CG and CB never line up), so the coupling
    # is what the command adds to the uncommanded motion.
    def after(motors):
        plant = astro_core.Plant(seed=0)
        plant.advance(motors, 4.0)
        return plant.truth()

    rest = after([0] * 8)
    assert abs(after(ROWS["+X"]).pitch - rest.pitch) > 1.0
    assert abs(after(ROWS["+Y"]).yaw - rest.yaw) > 2.0
