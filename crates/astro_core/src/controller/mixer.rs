//! Thruster mixing and output (ASTROFN1.C `JetSelect`, `FireMotors`, `EngageMotors`;
//! thesis Table 2.1.1). Motor order: LSX USX LPX UPX LY UY SZ PZ (indices 0–7).
//!
//! Sums are taken in `i32` and then saturated (SPEC §3.1 defect 4: the listing's `char` sums
//! could wrap); the fifth port word carries the direction bits (defect 5).

/// One hand-controller byte → signed command −15..15 (`(hc >> 3) − 16`, then +1 if negative,
/// so 0x78..0x87 all read 0).
///
/// ```
/// use astro_core::controller::mixer::strip_hc;
/// assert_eq!((strip_hc(0x00), strip_hc(0x80), strip_hc(0x7F), strip_hc(0xFF)), (-15, 0, 0, 15));
/// ```
#[inline]
pub fn strip_hc(hc: u8) -> i32 {
    let s = (hc >> 3) as i32 - 16;
    if s < 0 {
        s + 1
    } else {
        s
    }
}

/// The controller terms JetSelect adds to the hand controllers, thruster steps.
///
/// ```
/// use astro_core::controller::mixer::Terms;
/// let t = Terms { prop: [3, 0, 0], ..Terms::default() };
/// assert_eq!(t.integ, [0, 0]);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Terms {
    /// Proportional roll, pitch, yaw.
    pub prop: [i32; 3],
    /// Derivative roll, pitch, yaw.
    pub deriv: [i32; 3],
    /// Integral roll, pitch.
    pub integ: [i32; 2],
    /// Depth x, y, z.
    pub depth: [i32; 3],
}

/// JetSelect's signed sums per motor before saturation (Table 2.1.1). `thc`, `rhc` are raw
/// hand-controller bytes (0x80 centre).
///
/// ```
/// use astro_core::controller::mixer::{jet_sums, Terms};
/// // Full positive roll on the RHC: LY, PZ forward; UY, SZ reversed.
/// let s = jet_sums(&[0x80; 3], &[0xFF, 0x80, 0x80], &Terms::default());
/// assert_eq!(s, [0, 0, 0, 0, 15, -15, -15, 15]);
/// ```
#[inline]
pub fn jet_sums(thc: &[u8; 3], rhc: &[u8; 3], t: &Terms) -> [i32; 8] {
    let st = [strip_hc(thc[0]), strip_hc(thc[1]), strip_hc(thc[2])];
    let sr = [strip_hc(rhc[0]), strip_hc(rhc[1]), strip_hc(rhc[2])];
    let x = st[0] + t.depth[0];
    let y = st[1] + t.depth[1];
    let z = st[2] + t.depth[2];
    let roll = t.prop[0] + t.deriv[0] + t.integ[0] + sr[0];
    let pitch = t.prop[1] + t.deriv[1] + t.integ[1] + sr[1];
    let yaw = t.prop[2] + t.deriv[2] + sr[2];
    [
        x - pitch + yaw, // LSX
        x + pitch + yaw, // USX
        x - pitch - yaw, // LPX
        x + pitch - yaw, // UPX
        y + roll,        // LY
        y - roll,        // UY
        z - roll,        // SZ
        z + roll,        // PZ
    ]
}

/// Direction bits and magnitudes (the end of JetSelect): bit i set ⇔ sum i < 0; magnitude
/// clipped to `tmax` steps per motor.
///
/// ```
/// use astro_core::controller::mixer::saturate;
/// let (mags, signs) = saturate(&[20, -3, 0, 0, 0, 0, 0, -99], 15);
/// assert_eq!(mags, [15, 3, 0, 0, 0, 0, 0, 15]);
/// assert_eq!(signs, 0b1000_0010);
/// ```
#[inline]
pub fn saturate(sums: &[i32; 8], tmax: i32) -> ([u8; 8], u8) {
    // Branch-free (LLVM vectorises it): the signs of closed-loop sums are data, a branch on
    // each mispredicts.
    let mags = sums.map(|m| m.unsigned_abs().min(tmax.max(0) as u32) as u8);
    let mut signs = 0u8;
    for (i, &m) in sums.iter().enumerate() {
        signs |= ((m < 0) as u8) << i;
    }
    (mags, signs)
}

/// EngageMotors' five port words: PORT1A UY|LY, PORT1B UPX|LPX, PORT1C USX|LSX, PORT2A PZ|SZ
/// (high nibble | low nibble), PORT2C the direction bits.
///
/// ```
/// use astro_core::controller::mixer::port_words;
/// assert_eq!(port_words(&[1, 2, 3, 4, 5, 6, 7, 8], 0xA5), [0x65, 0x43, 0x21, 0x87, 0xA5]);
/// ```
#[inline]
pub fn port_words(mags: &[u8; 8], signs: u8) -> [u8; 5] {
    [
        (mags[5] << 4) | mags[4],
        (mags[3] << 4) | mags[2],
        (mags[1] << 4) | mags[0],
        (mags[7] << 4) | mags[6],
        signs,
    ]
}

/// What FireMotors sends in one cycle (see [`fire`] for an example).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fired {
    /// Final port words.
    pub ports: [u8; 5],
    /// `MotorFlips = signs ^ OldSigns`.
    pub flips: u8,
    /// Port words of the reversal-through-zero step (flipped motors at 0, new direction
    /// bits), sent first when `flips != 0`.
    pub zero_step: Option<[u8; 5]>,
}

/// FireMotors: a motor that changes direction is first commanded to 0 with the new direction
/// bit, then to its magnitude. `old_signs` is the listing's `static OldSigns`, updated here.
///
/// ```
/// use astro_core::controller::mixer::fire;
/// let mut old = 0u8;
/// let f = fire(&[3, 0, 0, 0, 0, 0, 0, 0], 0x01, &mut old);
/// assert_eq!(f.zero_step, Some([0, 0, 0, 0, 0x01]));
/// assert_eq!(f.ports[2], 3);
/// assert_eq!(old, 0x01);
/// ```
#[inline]
pub fn fire(mags: &[u8; 8], signs: u8, old_signs: &mut u8) -> Fired {
    let flips = signs ^ *old_signs;
    let zero_step = if flips != 0 {
        let mut tmp = *mags;
        for (i, m) in tmp.iter_mut().enumerate() {
            if flips & (1 << i) != 0 {
                *m = 0;
            }
        }
        Some(port_words(&tmp, signs))
    } else {
        None
    };
    *old_signs = signs;
    Fired { ports: port_words(mags, signs), flips, zero_step }
}

/// Signed motor commands −15..15 from magnitudes and direction bits.
///
/// ```
/// use astro_core::controller::mixer::signed_motors;
/// assert_eq!(signed_motors(&[1, 2, 0, 0, 0, 0, 0, 15], 0x82), [1, -2, 0, 0, 0, 0, 0, -15]);
/// ```
#[inline]
pub fn signed_motors(mags: &[u8; 8], signs: u8) -> [i8; 8] {
    let mut out = [0i8; 8];
    for i in 0..8 {
        // −m as (m ^ −1) + 1 where the bit is set, branch-free like `saturate`
        let neg = 0i8.wrapping_sub(((signs >> i) & 1) as i8);
        out[i] = ((mags[i] as i8) ^ neg).wrapping_sub(neg);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(roll: i32, pitch: i32, yaw: i32, x: i32, y: i32, z: i32) -> [i8; 8] {
        let t = Terms { prop: [roll, pitch, yaw], depth: [x, y, z], ..Terms::default() };
        let (m, s) = saturate(&jet_sums(&[0x80; 3], &[0x80; 3], &t), 15);
        signed_motors(&m, s)
    }

    #[test]
    fn table_2_1_1_rows() {
        // GIVEN one positive command per axis WHEN mixed THEN the listed thrusters fire with
        // the listed directions (Table 2.1.1, SPEC §2 frame)
        assert_eq!(one(0, 0, 0, 5, 0, 0), [5, 5, 5, 5, 0, 0, 0, 0]); // +x: all X forward
        assert_eq!(one(0, 0, 0, 0, 5, 0), [0, 0, 0, 0, 5, 5, 0, 0]); // +y: LY UY
        assert_eq!(one(0, 0, 0, 0, 0, 5), [0, 0, 0, 0, 0, 0, 5, 5]); // +z: SZ PZ
        assert_eq!(one(5, 0, 0, 0, 0, 0), [0, 0, 0, 0, 5, -5, -5, 5]); // roll
        assert_eq!(one(0, 5, 0, 0, 0, 0), [-5, 5, -5, 5, 0, 0, 0, 0]); // pitch
        assert_eq!(one(0, 0, 5, 0, 0, 0), [5, 5, -5, -5, 0, 0, 0, 0]); // yaw
    }

    #[test]
    fn wide_sums_do_not_wrap() {
        // GIVEN every input at full scale, so USX sums to 135 (a char would wrap to −121)
        let t = Terms { prop: [15, 15, 15], deriv: [15, 15, 15], integ: [15, 15], depth: [15, 15, 15] };
        let s = jet_sums(&[0xFF; 3], &[0xFF; 3], &t);
        assert_eq!(s, [15, 135, -75, 45, 90, -30, -30, 90]);
        // WHEN saturated THEN each motor is clipped to 15 with its true direction (defect 4)
        let (m, signs) = saturate(&s, 15);
        assert_eq!(m, [15; 8]);
        assert_eq!(signs, 0b0110_0100);
    }

    #[test]
    fn integral_does_not_drive_yaw() {
        // GIVEN only integral terms WHEN mixed THEN yaw-only pattern never appears
        let t = Terms { integ: [3, 0], ..Terms::default() };
        let s = jet_sums(&[0x80; 3], &[0x80; 3], &t);
        assert_eq!(s, [0, 0, 0, 0, 3, -3, -3, 3]);
    }

    #[test]
    fn reversal_goes_through_zero_only_for_flipped() {
        // GIVEN motor 0 forward last cycle WHEN it reverses and motor 1 keeps its direction
        let mut old = 0u8;
        fire(&[4, 4, 0, 0, 0, 0, 0, 0], 0, &mut old);
        let f = fire(&[6, 7, 0, 0, 0, 0, 0, 0], 0x01, &mut old);
        // THEN the zero step holds motor 0 at 0 and motor 1 at its new value
        assert_eq!(f.flips, 0x01);
        assert_eq!(f.zero_step, Some([0, 0, 0x70, 0, 0x01]));
        assert_eq!(f.ports, [0, 0, 0x76, 0, 0x01]);
        // and with no further change no zero step follows
        assert_eq!(fire(&[6, 7, 0, 0, 0, 0, 0, 0], 0x01, &mut old).zero_step, None);
    }
}
