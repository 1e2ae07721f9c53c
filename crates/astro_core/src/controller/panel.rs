//! Switch-panel semantics (ASTROMSG.C `RX_SPanel`, `RX_Euler`; WPVASTRO.C mode tests;
//! SPEC §3). Bit names from PVASTRO.H; in zero-reset mode 0x08/0x04/0x02 select the gauge
//! pair to level instead (PGADJ1/PGADJ4/PGADJ23).

use super::gauges::{capture_gyro_zeros, Zeros};

/// Main power (`PWR_SWITCH`).
pub const POWER: u8 = 0x80;
/// Proportional term on (`PropCtl`).
pub const PROP: u8 = 0x40;
/// Derivative term on (`DerFdBk`).
pub const DERIV: u8 = 0x20;
/// Zero-reset mode (`GYRO_RESET`).
pub const ZERO_RESET: u8 = 0x10;
/// Depth control on (`DepthCtl`).
pub const DEPTH: u8 = 0x08;
/// Zero reset: level gauge 1 to 2 (`PGADJ1`).
pub const PGADJ1: u8 = 0x08;
/// Integral term on (`IntgrlCtl`).
pub const INTEGRAL: u8 = 0x04;
/// Zero reset: level gauge 4 to 3 (`PGADJ4`).
pub const PGADJ4: u8 = 0x04;
/// Zero reset: level gauge 2 to 3 (`PGADJ23`).
pub const PGADJ23: u8 = 0x02;
/// Hand controllers disabled (`NOHCCMD`): treated as centred.
pub const NO_HC: u8 = 0x02;
/// Take data (`TKDATA`); no effect inside the core.
pub const TAKE_DATA: u8 = 0x01;

/// Side effects of a new switch byte (RX_SPanel): `(clear_integral, capture_depth)`.
/// Any change of 0x04 clears the sums, any change of 0x08 captures the hold depth, whatever
/// mode the other bits select (docs/controller.md D8).
///
/// ```
/// use astro_core::controller::panel::changes;
/// assert_eq!(changes(0x80, 0x8C), (true, true));
/// assert_eq!(changes(0xEC, 0xEC), (false, false));
/// ```
#[inline]
pub fn changes(old: u8, new: u8) -> (bool, bool) {
    let c = old ^ new;
    (c & INTEGRAL != 0, c & DEPTH != 0)
}

/// Hand controllers as the core sees them: centred when `NO_HC` is set.
///
/// ```
/// use astro_core::controller::panel::hand_controllers;
/// assert_eq!(hand_controllers(0x82, [0, 0, 0], [255; 3]), ([0x80; 3], [0x80; 3]));
/// ```
#[inline]
pub fn hand_controllers(panel: u8, thc: [u8; 3], rhc: [u8; 3]) -> ([u8; 3], [u8; 3]) {
    if panel & NO_HC != 0 {
        ([0x80; 3], [0x80; 3])
    } else {
        (thc, rhc)
    }
}

/// New gauge adjusts from raw counts in zero-reset mode (WPVASTRO.C): PGADJ1 `a2 − a1`,
/// PGADJ4 `a4 − a3`, PGADJ23 `a3 − a2` (1-based gauge numbers), others kept.
///
/// ```
/// use astro_core::controller::panel::gauge_zeros;
/// assert_eq!(gauge_zeros(0x1E, &[100, 110, 130, 160], [0, 0, 0]), [10, 30, 20]);
/// assert_eq!(gauge_zeros(0x10, &[100, 110, 130, 160], [1, 2, 3]), [1, 2, 3]);
/// ```
#[inline]
pub fn gauge_zeros(panel: u8, adnum: &[u16; 4], mut pgadj: [i32; 3]) -> [i32; 3] {
    let a = adnum.map(|v| v as i32);
    if panel & PGADJ1 != 0 {
        pgadj[0] = a[1] - a[0];
    }
    if panel & PGADJ4 != 0 {
        pgadj[1] = a[3] - a[2];
    }
    if panel & PGADJ23 != 0 {
        pgadj[2] = a[2] - a[1];
    }
    pgadj
}

/// The zero-reset capture of one cycle (WPVASTRO.C reset branch): gyro zeros re-taken from
/// this sample (read with zero offsets), and the gauge pairs selected by 0x08/0x04/0x02
/// levelled from the raw counts.
///
/// ```
/// use astro_core::controller::{gauges::Zeros, panel::zero_reset};
/// let z = zero_reset(0x10 | 0x08, &[2000, 2013, 2048, 2048], &[2048, 2048, 2048], Zeros::default());
/// assert_eq!(z.pgadj, [13, 0, 0]);
/// assert_eq!(z.gyroadj, [1, 0, 1]);
/// ```
#[inline]
pub fn zero_reset(panel: u8, gauges: &[u16; 4], gyros: &[u16; 3], zeros: Zeros) -> Zeros {
    Zeros { pgadj: gauge_zeros(panel, gauges, zeros.pgadj), gyroadj: capture_gyro_zeros(gyros) }
}

/// RX_Euler: integer degrees → the listing's radians, `deg·π/180` with the profile's π.
///
/// ```
/// use astro_core::controller::panel::euler_to_rad;
/// assert_eq!(euler_to_rad(180, 3.14159), 3.14159);
/// ```
#[inline]
pub fn euler_to_rad(deg: i32, pi: f64) -> f64 {
    deg as f64 * pi / 180.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::gauges::{adjust_gauges, attitude};
    use crate::controller::Profile;

    #[test]
    fn three_zeroing_positions_level_the_pairs() {
        // GIVEN raw gauges with offsets, taken in the three §4.0 zeroing positions
        let p = Profile::thesis();
        // top face level: 1 and 2 should read equal
        let top = [2000u16, 2013, 1900, 2300];
        let pg = gauge_zeros(PGADJ1 | ZERO_RESET, &top, [0, 0, 0]);
        // WHEN applied THEN pg1 == pg2
        let a = adjust_gauges(&top, &pg);
        assert_eq!(a[0], a[1]);
        // port side level: 4 and 3 equal
        let side = [2000u16, 1500, 2100, 2090];
        let pg = gauge_zeros(PGADJ4 | ZERO_RESET, &side, pg);
        let a = adjust_gauges(&side, &pg);
        assert_eq!(a[3], a[2]);
        // 45° roll: 2 and 3 equal
        let roll45 = [2400u16, 2000, 2007, 2300];
        let pg = gauge_zeros(PGADJ23 | ZERO_RESET, &roll45, pg);
        let a = adjust_gauges(&roll45, &pg);
        assert_eq!(a[1], a[2]);
        // WHEN the vehicle is back level (1–2 and 4–3 offsets as captured) THEN roll reads 0
        let level = [2000u16, 2013, 1900, 2300 - 400 + 10];
        let a = adjust_gauges(&level, &[13, 10, 0]);
        assert_eq!(attitude(&a, &p).gammac, 0.0);
    }

    #[test]
    fn integral_clear_on_toggle_only() {
        // GIVEN the integral bit unchanged WHEN others change THEN no clear
        assert_eq!(changes(0xE4, 0xE0 | 0x04 | 0x01), (false, false));
        assert_eq!(changes(0xE4, 0xE0), (true, false));
    }
}
