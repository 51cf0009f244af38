//! The motion4sim-class controller's two binary frames (issue 18; the output
//! thread comes next). Sources: docs.motion4sim.com, the pages "Position
//! Motion Mode" and "Direct Motion Mode"
//! (`https://docs.motion4sim.com/getting-started/publish-your-docs/position-motion-mode`
//! and `.../direct-motion-mode`).
//!
//! Position mode, [`POSITION_LEN`] = 36 bytes: `FC FC`, then eight 4-byte
//! values — f32 sway, surge, heave (mm), f32 yaw, roll, pitch (deg), u32
//! belt (the 7th actuator; we send 0) and a 4-byte placeholder (zero) —
//! then `0A 0D` (the docs' `<10><13>`, LF then CR, in that order).
//!
//! Direct mode, [`DIRECT_LEN`] = 28 bytes: `FF FF`, eight 24-bit actuator
//! codes (0x000000 lowest, 0x7FFFFF middle, 0xFFFFFF highest), then
//! `0A 0D`.
//!
//! Unconfirmed (the docs do not say):
//! - the byte order of Position mode's 4-byte values. We send
//!   little-endian: the controllers are little-endian MCUs fed by Windows
//!   PC software (SimTools, FlyPT Mover) that writes native floats.
//! - the byte order of Direct mode's 24-bit codes. We send the most
//!   significant byte first, as SimTools' and FlyPT Mover's binary axis
//!   outputs do.
//! - the sign conventions of Position mode's DOFs (which way is positive
//!   sway, yaw, ...); the caller maps its frame onto the controller's.
//! - how a code maps onto an actuator's stroke beyond the three points the
//!   docs give; we take it as linear ([`actuator_code`]).

/// Position mode's header.
pub const POSITION_HEADER: [u8; 2] = [0xFC, 0xFC];
/// Direct mode's header.
pub const DIRECT_HEADER: [u8; 2] = [0xFF, 0xFF];
/// Both modes' footer: LF then CR.
pub const FOOTER: [u8; 2] = [0x0A, 0x0D];

/// A Position-mode packet's length, bytes.
pub const POSITION_LEN: usize = 36;
/// A Direct-mode packet's length, bytes.
pub const DIRECT_LEN: usize = 28;
/// The Direct-mode code of an actuator at mid-stroke.
pub const DIRECT_MID: u32 = 0x7F_FFFF;
/// The Direct-mode code of an actuator at the top of its stroke (the
/// largest 24-bit value).
pub const DIRECT_MAX: u32 = 0xFF_FFFF;

/// A platform pose in Position mode's units, in the packet's order. The
/// signs are the controller's (unconfirmed, see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PositionValues {
    /// Sway, mm.
    pub sway_mm: f32,
    /// Surge, mm.
    pub surge_mm: f32,
    /// Heave, mm.
    pub heave_mm: f32,
    /// Yaw, degrees.
    pub yaw_deg: f32,
    /// Roll, degrees.
    pub roll_deg: f32,
    /// Pitch, degrees.
    pub pitch_deg: f32,
}

impl PositionValues {
    /// The six values in the packet's order, with their names (for errors).
    fn named(&self) -> [(&'static str, f32); 6] {
        [
            ("sway (mm)", self.sway_mm),
            ("surge (mm)", self.surge_mm),
            ("heave (mm)", self.heave_mm),
            ("yaw (deg)", self.yaw_deg),
            ("roll (deg)", self.roll_deg),
            ("pitch (deg)", self.pitch_deg),
        ]
    }
}

/// Why bytes are not a motion4sim packet.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PacketError {
    /// The wrong length.
    #[error("{expected} bytes expected, got {got}")]
    Length {
        /// The mode's length.
        expected: usize,
        /// The bytes' length.
        got: usize,
    },
    /// The first two bytes are not the mode's header.
    #[error(
        "header {:02X} {:02X} expected, got {:02X} {:02X}",
        .expected[0], .expected[1], .got[0], .got[1]
    )]
    Header {
        /// The mode's header.
        expected: [u8; 2],
        /// The bytes' first two.
        got: [u8; 2],
    },
    /// The last two bytes are not `0A 0D`.
    #[error(
        "footer {:02X} {:02X} expected, got {:02X} {:02X}",
        FOOTER[0], FOOTER[1], .got[0], .got[1]
    )]
    Footer {
        /// The bytes' last two.
        got: [u8; 2],
    },
    /// Position mode: the belt value (7th actuator) is not 0, which we
    /// never send.
    #[error("belt (7th actuator, bytes 26-29) 0 expected, got {0}")]
    Belt(u32),
    /// Position mode: the placeholder (8th slot) is not zero.
    #[error("placeholder (bytes 30-33) 0 expected, got {0:#010X}")]
    Pad(u32),
    /// Position mode: a value is not a finite number.
    #[error("{name} is not a finite number (bits {bits:#010X})")]
    NotFinite {
        /// The value's name and unit, e.g. "sway (mm)".
        name: &'static str,
        /// Its bits.
        bits: u32,
    },
}

/// A Position-mode packet of a pose. A value that is not finite is sent as
/// 0 (the centre) — the caller never passes one (the output thread checks
/// its frames), this only keeps a NaN off the wire. The belt value and the
/// placeholder are 0.
pub fn position(p: &PositionValues) -> [u8; POSITION_LEN] {
    let mut b = [0u8; POSITION_LEN];
    b[..2].copy_from_slice(&POSITION_HEADER);
    for (i, (_, v)) in p.named().iter().enumerate() {
        let v = if v.is_finite() { *v } else { 0.0 };
        b[2 + 4 * i..6 + 4 * i].copy_from_slice(&v.to_le_bytes());
    }
    // Bytes 26..34, the belt value and the placeholder, stay zero.
    b[POSITION_LEN - 2..].copy_from_slice(&FOOTER);
    b
}

/// Checks the length, header and footer shared by both modes.
fn check_frame(b: &[u8], len: usize, header: [u8; 2]) -> Result<(), PacketError> {
    if b.len() != len {
        return Err(PacketError::Length {
            expected: len,
            got: b.len(),
        });
    }
    let got = [b[0], b[1]];
    if got != header {
        return Err(PacketError::Header {
            expected: header,
            got,
        });
    }
    let got = [b[len - 2], b[len - 1]];
    if got != FOOTER {
        return Err(PacketError::Footer { got });
    }
    Ok(())
}

/// Reads a Position-mode packet (for tests, tools and stand-in
/// controllers): refuses the wrong length, header or footer, a belt value
/// or placeholder that is not 0, and a value that is not finite.
pub fn parse_position(b: &[u8]) -> Result<PositionValues, PacketError> {
    check_frame(b, POSITION_LEN, POSITION_HEADER)?;
    let word = |i: usize| u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    let belt = word(26);
    if belt != 0 {
        return Err(PacketError::Belt(belt));
    }
    let pad = word(30);
    if pad != 0 {
        return Err(PacketError::Pad(pad));
    }
    let mut v = [0f32; 6];
    let names = PositionValues::default().named();
    for (k, (f, (name, _))) in v.iter_mut().zip(names).enumerate() {
        let bits = word(2 + 4 * k);
        *f = f32::from_bits(bits);
        if !f.is_finite() {
            return Err(PacketError::NotFinite { name, bits });
        }
    }
    let [sway_mm, surge_mm, heave_mm, yaw_deg, roll_deg, pitch_deg] = v;
    Ok(PositionValues {
        sway_mm,
        surge_mm,
        heave_mm,
        yaw_deg,
        roll_deg,
        pitch_deg,
    })
}

/// A Direct-mode packet of eight actuator codes, each sent as 3 bytes, most
/// significant first. A code above [`DIRECT_MAX`] is sent as
/// [`DIRECT_MAX`] (the top of the stroke), not truncated.
pub fn direct(codes: &[u32; 8]) -> [u8; DIRECT_LEN] {
    let mut b = [0u8; DIRECT_LEN];
    b[..2].copy_from_slice(&DIRECT_HEADER);
    for (i, c) in codes.iter().enumerate() {
        let [_, hi, mid, lo] = (*c).min(DIRECT_MAX).to_be_bytes();
        b[2 + 3 * i..5 + 3 * i].copy_from_slice(&[hi, mid, lo]);
    }
    b[DIRECT_LEN - 2..].copy_from_slice(&FOOTER);
    b
}

/// Reads a Direct-mode packet's eight codes (for tests, tools and stand-in
/// controllers): refuses the wrong length, header or footer.
pub fn parse_direct(b: &[u8]) -> Result<[u32; 8], PacketError> {
    check_frame(b, DIRECT_LEN, DIRECT_HEADER)?;
    let mut codes = [0u32; 8];
    for (i, c) in codes.iter_mut().enumerate() {
        let j = 2 + 3 * i;
        *c = u32::from_be_bytes([0, b[j], b[j + 1], b[j + 2]]);
    }
    Ok(codes)
}

/// The Direct-mode code of an actuator's length `length_m` on a stroke from
/// `min_m` (code 0) to `max_m` (code [`DIRECT_MAX`]), m: linear, the floor
/// of u·0xFFFFFF with u = (length − min)/(max − min) clamped to [0, 1]. So
/// a length outside the stroke is sent as its end, and mid-stroke is
/// exactly [`DIRECT_MID`] (u·0xFFFFFF = 8388607.5 floors to 0x7FFFFF).
///
/// The caller never passes a NaN length nor a stroke with `max_m <=
/// min_m` or a non-finite end (profiles are validated, frames checked);
/// should one reach here, the code is [`DIRECT_MID`], not a wild value.
pub fn actuator_code(length_m: f64, min_m: f64, max_m: f64) -> u32 {
    // NaN comparisons are false: a NaN end fails this test too.
    if !(min_m.is_finite() && max_m.is_finite() && max_m > min_m) || length_m.is_nan() {
        return DIRECT_MID;
    }
    let u = ((length_m - min_m) / (max_m - min_m)).clamp(0.0, 1.0);
    // u·MAX is in [0, MAX]: the cast is exact after the floor.
    (u * f64::from(DIRECT_MAX)).floor() as u32
}

/// The length, m, that a Direct-mode code stands for on a stroke from
/// `min_m` to `max_m` (for tests and stand-in controllers): the middle of
/// the lengths that [`actuator_code`] gives `code` — so
/// `actuator_code(length_of_code(c, ..), ..) == c` for every code — except
/// [`DIRECT_MAX`] (and above, clamped), which gives `max_m` exactly. Code 0
/// gives `min_m` plus half a code (3·10⁻⁸ of the stroke).
pub fn length_of_code(code: u32, min_m: f64, max_m: f64) -> f64 {
    if code >= DIRECT_MAX {
        return max_m;
    }
    let u = (f64::from(code) + 0.5) / f64::from(DIRECT_MAX);
    min_m + u * (max_m - min_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose() -> PositionValues {
        PositionValues {
            sway_mm: 1.0,
            surge_mm: -2.0,
            heave_mm: 0.5,
            yaw_deg: 0.1,
            roll_deg: -0.2,
            pitch_deg: 100.0,
        }
    }

    #[test]
    fn a_position_packet_is_header_six_little_endian_floats_two_zero_words_and_lf_cr() {
        // 1.0 = 3F800000, -2.0 = C0000000, 0.5 = 3F000000,
        // 0.1 = 3DCCCCCD, -0.2 = BE4CCCCD, 100.0 = 42C80000.
        #[rustfmt::skip]
        let expected: [u8; 36] = [
            0xFC, 0xFC,
            0x00, 0x00, 0x80, 0x3F, // sway
            0x00, 0x00, 0x00, 0xC0, // surge
            0x00, 0x00, 0x00, 0x3F, // heave
            0xCD, 0xCC, 0xCC, 0x3D, // yaw
            0xCD, 0xCC, 0x4C, 0xBE, // roll
            0x00, 0x00, 0xC8, 0x42, // pitch
            0x00, 0x00, 0x00, 0x00, // belt
            0x00, 0x00, 0x00, 0x00, // placeholder
            0x0A, 0x0D,
        ];
        assert_eq!(position(&pose()), expected);
    }

    #[test]
    fn a_position_packet_reads_back_bit_for_bit() {
        let p = pose();
        let back = parse_position(&position(&p)).expect("a packet of ours");
        assert_eq!(back, p);
        assert_eq!(back.pitch_deg.to_bits(), p.pitch_deg.to_bits());
        assert_eq!(
            parse_position(&position(&PositionValues::default())),
            Ok(PositionValues::default())
        );
    }

    #[test]
    fn a_non_finite_position_value_is_sent_as_zero() {
        let p = PositionValues {
            heave_mm: f32::NAN,
            roll_deg: f32::INFINITY,
            ..pose()
        };
        let back = parse_position(&position(&p)).expect("a packet of ours");
        assert_eq!(back.heave_mm, 0.0);
        assert_eq!(back.roll_deg, 0.0);
        assert_eq!(back.sway_mm, 1.0);
    }

    #[test]
    fn a_bad_position_packet_is_refused_with_what_is_wrong() {
        let good = position(&pose());
        assert_eq!(
            parse_position(&good[..35]),
            Err(PacketError::Length {
                expected: 36,
                got: 35
            })
        );
        assert_eq!(
            parse_position(&direct(&[0; 8])),
            Err(PacketError::Length {
                expected: 36,
                got: 28
            })
        );
        let mut b = good;
        b[1] = 0;
        assert_eq!(
            parse_position(&b),
            Err(PacketError::Header {
                expected: [0xFC, 0xFC],
                got: [0xFC, 0x00]
            })
        );
        let mut b = good;
        b[34..].copy_from_slice(&[0x0D, 0x0A]);
        assert_eq!(
            parse_position(&b),
            Err(PacketError::Footer { got: [0x0D, 0x0A] })
        );
        let mut b = good;
        b[26] = 5;
        assert_eq!(parse_position(&b), Err(PacketError::Belt(5)));
        let mut b = good;
        b[33] = 0x30;
        assert_eq!(parse_position(&b), Err(PacketError::Pad(0x3000_0000)));
        let mut b = good;
        b[22..26].copy_from_slice(&f32::NAN.to_le_bytes());
        assert_eq!(
            parse_position(&b),
            Err(PacketError::NotFinite {
                name: "pitch (deg)",
                bits: f32::NAN.to_bits()
            })
        );
        let mut b = good;
        b[2..6].copy_from_slice(&f32::NEG_INFINITY.to_le_bytes());
        assert!(matches!(
            parse_position(&b),
            Err(PacketError::NotFinite {
                name: "sway (mm)",
                ..
            })
        ));
    }

    #[test]
    fn errors_say_what_was_expected_and_what_came() {
        assert_eq!(
            PacketError::Length {
                expected: 36,
                got: 35
            }
            .to_string(),
            "36 bytes expected, got 35"
        );
        assert_eq!(
            PacketError::Header {
                expected: POSITION_HEADER,
                got: [0xFC, 0]
            }
            .to_string(),
            "header FC FC expected, got FC 00"
        );
        assert_eq!(
            PacketError::Footer { got: [0x0D, 0x0A] }.to_string(),
            "footer 0A 0D expected, got 0D 0A"
        );
        assert_eq!(
            PacketError::Pad(0x3000_0000).to_string(),
            "placeholder (bytes 30-33) 0 expected, got 0x30000000"
        );
        assert_eq!(
            PacketError::NotFinite {
                name: "pitch (deg)",
                bits: 0x7FC0_0000
            }
            .to_string(),
            "pitch (deg) is not a finite number (bits 0x7FC00000)"
        );
    }

    #[test]
    fn a_direct_packet_is_header_eight_big_endian_24_bit_codes_and_lf_cr() {
        let codes = [
            0x00_0000, 0x7F_FFFF, 0xFF_FFFF, 0x12_3456, 0x00_0001, 0xAB_CDEF, 0x80_0000, 0x00_00FF,
        ];
        #[rustfmt::skip]
        let expected: [u8; 28] = [
            0xFF, 0xFF,
            0x00, 0x00, 0x00,
            0x7F, 0xFF, 0xFF,
            0xFF, 0xFF, 0xFF,
            0x12, 0x34, 0x56,
            0x00, 0x00, 0x01,
            0xAB, 0xCD, 0xEF,
            0x80, 0x00, 0x00,
            0x00, 0x00, 0xFF,
            0x0A, 0x0D,
        ];
        let b = direct(&codes);
        assert_eq!(b, expected);
        assert_eq!(parse_direct(&b), Ok(codes));
    }

    #[test]
    fn a_direct_code_above_24_bits_is_sent_as_the_top() {
        let b = direct(&[0x100_0000, u32::MAX, 0x1FF_FFFF, 0, 0, 0, 0, 0]);
        assert_eq!(b[2..11], [0xFF; 9]);
        assert_eq!(
            parse_direct(&b),
            Ok([DIRECT_MAX, DIRECT_MAX, DIRECT_MAX, 0, 0, 0, 0, 0])
        );
    }

    #[test]
    fn a_bad_direct_packet_is_refused_with_what_is_wrong() {
        let good = direct(&[DIRECT_MID; 8]);
        assert_eq!(
            parse_direct(&[good.as_slice(), &[0]].concat()),
            Err(PacketError::Length {
                expected: 28,
                got: 29
            })
        );
        assert_eq!(
            parse_direct(&[]),
            Err(PacketError::Length {
                expected: 28,
                got: 0
            })
        );
        let mut b = good;
        b[0] = 0xFC;
        assert_eq!(
            parse_direct(&b),
            Err(PacketError::Header {
                expected: [0xFF, 0xFF],
                got: [0xFC, 0xFF]
            })
        );
        let mut b = good;
        b[27] = 0;
        assert_eq!(
            parse_direct(&b),
            Err(PacketError::Footer { got: [0x0A, 0x00] })
        );
    }

    #[test]
    fn the_ends_and_the_middle_of_the_stroke_give_the_documented_codes() {
        for (min, max) in [
            (0.0, 1.0),
            (0.1, 0.5),
            (0.55, 0.85),
            (-0.1, 0.1),
            (0.3, 0.7),
        ] {
            assert_eq!(actuator_code(min, min, max), 0);
            assert_eq!(actuator_code(max, min, max), DIRECT_MAX);
            assert_eq!(actuator_code((min + max) / 2.0, min, max), DIRECT_MID);
        }
        // A quarter: floor(0.25 · 16777215) = floor(4194303.75).
        assert_eq!(actuator_code(0.25, 0.0, 1.0), 4_194_303);
    }

    #[test]
    fn a_length_beyond_the_stroke_is_clamped_to_its_end() {
        assert_eq!(actuator_code(-0.1, 0.1, 0.5), 0);
        assert_eq!(actuator_code(0.6, 0.1, 0.5), DIRECT_MAX);
        assert_eq!(actuator_code(f64::NEG_INFINITY, 0.1, 0.5), 0);
        assert_eq!(actuator_code(f64::INFINITY, 0.1, 0.5), DIRECT_MAX);
    }

    #[test]
    fn a_nan_length_or_a_degenerate_stroke_gives_the_middle() {
        assert_eq!(actuator_code(f64::NAN, 0.1, 0.5), DIRECT_MID);
        assert_eq!(actuator_code(0.3, 0.5, 0.5), DIRECT_MID);
        assert_eq!(actuator_code(0.3, 0.5, 0.1), DIRECT_MID);
        assert_eq!(actuator_code(0.3, f64::NAN, 0.5), DIRECT_MID);
        assert_eq!(actuator_code(0.3, 0.1, f64::INFINITY), DIRECT_MID);
    }

    #[test]
    fn a_code_turned_into_a_length_gives_the_same_code_back() {
        for (min, max) in [(0.0, 1.0), (0.1, 0.5), (0.412, 0.637), (-0.1, 0.1)] {
            for c in (0..=DIRECT_MAX)
                .step_by(997)
                .chain([1, DIRECT_MID, DIRECT_MAX - 1])
            {
                let l = length_of_code(c, min, max);
                assert!((min..=max).contains(&l), "{c} {l}");
                assert_eq!(actuator_code(l, min, max), c, "{min} {max} {c}");
            }
            assert_eq!(length_of_code(DIRECT_MAX, min, max), max);
            assert_eq!(length_of_code(u32::MAX, min, max), max);
            assert!((length_of_code(0, min, max) - min).abs() < 1e-7 * (max - min));
        }
    }
}
