//! A user-defined frame, the way SimTools, FlyPT Mover and SimHub users
//! write their controllers' protocols (issue 18; the output thread comes
//! next). Those tools have no fixed formats: an output is a template of
//! literal text and bytes with placeholders such as `<Axis1a>`, each
//! rendered as an N-bit binary number or as decimal text — e.g. an SMC3
//! controller's `[A<Axis1a>][B<Axis2a>][C<Axis3a>]` at 10 bits binary, or
//! SimHub's "Generic UDP" `NULLCAT,<Axis1>,<Axis2>,…` in decimal. This
//! module reads such a template and renders our frames into it.
//!
//! # Syntax
//!
//! A template is a frame, a bit depth and an encoding.
//!
//! The frame:
//!
//! - Plain characters are sent as they are (their UTF-8 bytes): `A`, `,`,
//!   `[`, a space. A lone `>` is a plain character too.
//! - `<N>`, N a decimal number from 0 to 255: that one byte. `<13><10>` is
//!   CR LF, `<255>` is `FF`, `<60>` is a literal `<` (which cannot be written
//!   plain: a `<` opens a placeholder).
//! - `<Axis1a>` … `<Axis6a>`: actuator 1 to 6, its length over its stroke.
//!   `<Axis1>` … `<Axis6>` (SimHub's spelling) are the same.
//! - `<Surge>`, `<Sway>`, `<Heave>`, `<Roll>`, `<Pitch>`, `<Yaw>`: the
//!   platform's pose in that degree of freedom, over its range.
//! - Names are case-sensitive, as written here. Anything else between `<`
//!   and `>` is refused, naming it and its byte offset in the frame; so are
//!   a `<` that no `>` closes, and an empty frame.
//!
//! The bit depth, 1 to 32: each value — a fraction u of its range, 0 at
//! the range's minimum and 1 at its maximum — is sent as the code
//! round(u·(2^bits − 1)), with u clamped to [0, 1] first. So at 10 bits the
//! minimum is 0, the middle (u = 0.5) 512 and the maximum 1023. A value
//! that is not a number (which the loop never sends) goes out as the
//! middle code, the code of u = 0.5.
//!
//! The encoding:
//!
//! - `binary`: each code as ceil(bits/8) bytes, most significant first (10
//!   bits: 2 bytes, `03 FF` at the maximum; 24 bits: 3 bytes).
//! - `decimal`: each code as ASCII decimal digits, no padding, no sign
//!   (`0`, `512`, `1023`).
//!
//! A decimal value's length varies, so a reader finds its end at the first
//! byte that is not a digit. A decimal frame where a value is followed
//! directly by a literal digit (`<Axis1>0`, `<Axis1><48>`) or by another
//! value (`<Axis1><Axis2>`) could not be read back, and is refused: put a
//! separator between them.
//!
//! # Examples
//!
//! | frame | bits | encoding | actuators 1-3 at 0, 0.5, 1 |
//! |---|---|---|---|
//! | `[A<Axis1a>][B<Axis2a>][C<Axis3a>]` | 10 | binary | `[A` `00 00` `][B` `02 00` `][C` `03 FF` `]` |
//! | `NULLCAT,<Axis1>,<Axis2>,<Axis3><13><10>` | 8 | decimal | `NULLCAT,0,128,255` CR LF |

use std::fmt;
use std::str::FromStr;

/// The degrees of freedom's placeholder names, in [`Values::dofs`]'s order.
pub const DOF_NAMES: [&str; 6] = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"];

/// How many actuators a template can name (`<Axis1a>` … `<Axis6a>`).
pub const ACTUATORS: usize = 6;

/// What the errors list as the known placeholders.
const KNOWN: &str = "<Axis1a>..<Axis6a> (or <Axis1>..<Axis6>), <Surge>, <Sway>, <Heave>, \
                     <Roll>, <Pitch>, <Yaw>, and <0>..<255> for a byte";

/// How a template writes its values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Each code as ceil(bits/8) bytes, most significant first.
    Binary,
    /// Each code as ASCII decimal digits, no padding.
    Decimal,
}

impl FromStr for Encoding {
    type Err = TemplateError;

    /// `binary` or `decimal`, as written.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "binary" => Ok(Self::Binary),
            "decimal" => Ok(Self::Decimal),
            _ => Err(TemplateError::Encoding(s.to_owned())),
        }
    }
}

impl fmt::Display for Encoding {
    /// `binary` or `decimal` (what [`FromStr`] reads).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Binary => "binary",
            Self::Decimal => "decimal",
        })
    }
}

/// A value's placeholder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Placeholder {
    /// A degree of freedom: the index into [`Values::dofs`] (0 surge, 1 sway,
    /// 2 heave, 3 roll, 4 pitch, 5 yaw; see [`DOF_NAMES`]).
    Dof(usize),
    /// An actuator: the index into [`Values::actuators`] (0 is `<Axis1a>`).
    Actuator(usize),
}

impl Placeholder {
    /// Its fraction in `values`; NaN for an index out of range (which a
    /// parsed template never holds).
    fn fraction(self, values: &Values) -> f64 {
        match self {
            Self::Dof(i) => values.dofs.get(i),
            Self::Actuator(i) => values.actuators.get(i),
        }
        .copied()
        .unwrap_or(f64::NAN)
    }

    /// The placeholder a name between `<` and `>` stands for.
    fn of_name(name: &str) -> Option<Self> {
        if let Some(i) = DOF_NAMES.iter().position(|n| *n == name) {
            return Some(Self::Dof(i));
        }
        let n = name.strip_prefix("Axis")?;
        let n = n.strip_suffix('a').unwrap_or(n);
        match n.as_bytes() {
            [d @ b'1'..=b'6'] => Some(Self::Actuator(usize::from(d - b'1'))),
            _ => None,
        }
    }
}

impl fmt::Display for Placeholder {
    /// The placeholder's text: `<Surge>`, `<Axis1a>` (the canonical
    /// spelling, also for a frame that wrote `<Axis1>`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Dof(i) => match DOF_NAMES.get(i) {
                Some(n) => write!(f, "<{n}>"),
                None => write!(f, "<Dof{i}?>"),
            },
            Self::Actuator(i) => write!(f, "<Axis{}a>", i + 1),
        }
    }
}

/// The values a frame is rendered from: each a fraction u of its range,
/// 0 at the minimum and 1 at the maximum (clamped to [0, 1]; a NaN renders
/// as the middle code).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Values {
    /// The pose's degrees of freedom: surge, sway, heave, roll, pitch, yaw,
    /// each over its range (fraction).
    pub dofs: [f64; 6],
    /// Actuators 1-6, each its length over its stroke (fraction).
    pub actuators: [f64; ACTUATORS],
}

/// The codes read from a packet by [`Template::decode`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decoded {
    /// Each value placeholder's code, in the frame's order (a placeholder
    /// that the frame names twice is here twice).
    pub values: Vec<(Placeholder, u32)>,
}

/// Why a template, an encoding's name or a packet is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TemplateError {
    /// The frame is empty.
    #[error("empty frame: a template needs at least one character")]
    Empty,
    /// The bit depth is 0 or above 32.
    #[error("bit depth {0}: 1 to 32 bits")]
    BitDepth(u32),
    /// An encoding's name is neither `binary` nor `decimal`.
    #[error("encoding \"{0}\": binary or decimal")]
    Encoding(String),
    /// A `<` that no `>` closes (before the end or the next `<`).
    #[error("unterminated < at byte {offset}: no > closes it (write <60> for a literal <)")]
    Unterminated {
        /// The `<`'s byte offset in the frame.
        offset: usize,
    },
    /// A name between `<` and `>` that is neither a byte nor a value.
    #[error("unknown placeholder <{name}> at byte {offset}; known: {KNOWN}")]
    Unknown {
        /// The text between `<` and `>`.
        name: String,
        /// The `<`'s byte offset in the frame.
        offset: usize,
    },
    /// `<N>` with N above 255.
    #[error("byte <{digits}> at byte {offset} is out of range: 0 to 255")]
    ByteRange {
        /// The digits between `<` and `>`.
        digits: String,
        /// The `<`'s byte offset in the frame.
        offset: usize,
    },
    /// A decimal frame's value followed directly by a literal digit.
    #[error(
        "{placeholder} at byte {offset} is followed directly by the digit '{digit}': \
         in a decimal frame the two could not be told apart; put a separator between them"
    )]
    DecimalBeforeDigit {
        /// The value.
        placeholder: Placeholder,
        /// Its `<`'s byte offset in the frame.
        offset: usize,
        /// The digit.
        digit: char,
    },
    /// A decimal frame's value followed directly by another value.
    #[error(
        "{placeholder} at byte {offset} is followed directly by {next}: \
         in a decimal frame the two could not be told apart; put a separator between them"
    )]
    DecimalBeforeValue {
        /// The value.
        placeholder: Placeholder,
        /// Its `<`'s byte offset in the frame.
        offset: usize,
        /// The value after it.
        next: Placeholder,
    },
    /// Decoding: the packet ends where a literal byte was expected.
    #[error(
        "packet too short: it ends at byte {offset}, where the literal byte {expected:02X} was expected"
    )]
    ShortLiteral {
        /// The packet's length, where the byte was expected.
        offset: usize,
        /// The literal byte.
        expected: u8,
    },
    /// Decoding: the packet ends inside a binary value.
    #[error("packet too short: {placeholder} at byte {offset} needs {needed} bytes, {got} left")]
    ShortValue {
        /// The value.
        placeholder: Placeholder,
        /// The value's byte offset in the packet.
        offset: usize,
        /// Its bytes.
        needed: usize,
        /// The bytes the packet has left.
        got: usize,
    },
    /// Decoding: a byte is not the frame's literal byte.
    #[error("byte {offset}: {expected:02X} expected (the frame's literal), got {got:02X}")]
    Literal {
        /// The byte's offset in the packet.
        offset: usize,
        /// The frame's byte.
        expected: u8,
        /// The packet's byte.
        got: u8,
    },
    /// Decoding: no digit where a decimal value was expected.
    #[error("{placeholder} at byte {offset}: decimal digits expected, none found")]
    NoDigits {
        /// The value.
        placeholder: Placeholder,
        /// The byte offset in the packet where it was expected.
        offset: usize,
    },
    /// Decoding: a code above the bit depth's maximum.
    #[error("{placeholder} at byte {offset}: code {code} is above the maximum {max}")]
    CodeRange {
        /// The value.
        placeholder: Placeholder,
        /// The value's byte offset in the packet.
        offset: usize,
        /// The code read (saturated at u64's maximum).
        code: u64,
        /// The bit depth's maximum code.
        max: u32,
    },
    /// Decoding: bytes after the frame's end.
    #[error("{count} bytes after the frame's end at byte {offset}")]
    Trailing {
        /// The frame's end in the packet.
        offset: usize,
        /// The bytes after it.
        count: usize,
    },
}

/// A piece of a parsed frame.
#[derive(Clone, Debug, PartialEq)]
enum Item {
    /// Bytes sent as they are (consecutive literals are merged: never empty).
    Literal(Vec<u8>),
    /// A value.
    Value(Placeholder),
}

/// A parsed, validated template: a frame, a bit depth and an encoding (see
/// the module doc for the syntax).
#[derive(Clone, Debug, PartialEq)]
pub struct Template {
    items: Vec<Item>,
    bits: u32,
    encoding: Encoding,
}

impl Template {
    /// Parses `frame` and checks it with `bits` (1 to 32) and `encoding`.
    /// Refuses an empty frame, a bit depth out of range, an unknown or
    /// unterminated placeholder, a byte above 255 and, in a decimal frame, a
    /// value followed directly by a literal digit or another value.
    pub fn parse(frame: &str, bits: u32, encoding: Encoding) -> Result<Self, TemplateError> {
        if frame.is_empty() {
            return Err(TemplateError::Empty);
        }
        if !(1..=32).contains(&bits) {
            return Err(TemplateError::BitDepth(bits));
        }
        // The items, each with its offset in the frame.
        let mut items: Vec<(Item, usize)> = Vec::new();
        let push_literal = |items: &mut Vec<(Item, usize)>, bytes: &[u8], offset: usize| {
            if let Some((Item::Literal(l), _)) = items.last_mut() {
                l.extend_from_slice(bytes);
            } else {
                items.push((Item::Literal(bytes.to_vec()), offset));
            }
        };
        let mut rest = frame;
        while !rest.is_empty() {
            let offset = frame.len() - rest.len();
            let Some(open) = rest.find('<') else {
                push_literal(&mut items, rest.as_bytes(), offset);
                break;
            };
            if open > 0 {
                push_literal(&mut items, &rest.as_bytes()[..open], offset);
            }
            let offset = offset + open;
            let after = &rest[open + 1..];
            let close = match after.find(['<', '>']) {
                Some(c) if after.as_bytes()[c] == b'>' => c,
                _ => return Err(TemplateError::Unterminated { offset }),
            };
            let name = &after[..close];
            rest = &after[close + 1..];
            if !name.is_empty() && name.bytes().all(|b| b.is_ascii_digit()) {
                match name.parse::<u8>() {
                    Ok(b) => push_literal(&mut items, &[b], offset),
                    Err(_) => {
                        return Err(TemplateError::ByteRange {
                            digits: name.to_owned(),
                            offset,
                        });
                    }
                }
            } else if let Some(p) = Placeholder::of_name(name) {
                items.push((Item::Value(p), offset));
            } else {
                return Err(TemplateError::Unknown {
                    name: name.to_owned(),
                    offset,
                });
            }
        }
        if encoding == Encoding::Decimal {
            for pair in items.windows(2) {
                let (Item::Value(placeholder), offset) = pair[0] else {
                    continue;
                };
                match &pair[1].0 {
                    Item::Value(next) => {
                        return Err(TemplateError::DecimalBeforeValue {
                            placeholder,
                            offset,
                            next: *next,
                        });
                    }
                    Item::Literal(l) => {
                        if let Some(&d) = l.first().filter(|d| d.is_ascii_digit()) {
                            return Err(TemplateError::DecimalBeforeDigit {
                                placeholder,
                                offset,
                                digit: char::from(d),
                            });
                        }
                    }
                }
            }
        }
        Ok(Self {
            items: items.into_iter().map(|(item, _)| item).collect(),
            bits,
            encoding,
        })
    }

    /// Renders a frame of `values` into `out`, which is cleared first (so
    /// that an output thread reuses one buffer).
    pub fn render(&self, values: &Values, out: &mut Vec<u8>) {
        out.clear();
        for item in &self.items {
            match item {
                Item::Literal(l) => out.extend_from_slice(l),
                Item::Value(p) => self.push_code(self.code(p.fraction(values)), out),
            }
        }
    }

    /// Appends a code in the template's encoding.
    fn push_code(&self, code: u32, out: &mut Vec<u8>) {
        match self.encoding {
            Encoding::Binary => {
                let n = self.binary_len();
                out.extend_from_slice(&code.to_be_bytes()[4 - n..]);
            }
            Encoding::Decimal => {
                // u32::MAX has 10 digits.
                let mut digits = [0u8; 10];
                let mut i = digits.len();
                let mut c = code;
                loop {
                    i -= 1;
                    digits[i] = b'0' + (c % 10) as u8;
                    c /= 10;
                    if c == 0 {
                        break;
                    }
                }
                out.extend_from_slice(&digits[i..]);
            }
        }
    }

    /// A binary value's bytes: ceil(bits/8), 1 to 4.
    fn binary_len(&self) -> usize {
        self.bits.div_ceil(8) as usize
    }

    /// The code of a fraction u of a range: round(u·(2^bits − 1)) with u
    /// clamped to [0, 1]; a NaN gives the code of 0.5 (the middle).
    pub fn code(&self, fraction: f64) -> u32 {
        let u = if fraction.is_nan() {
            0.5
        } else {
            fraction.clamp(0.0, 1.0)
        };
        // In [0, max_code] after the clamp: the cast is exact.
        (u * f64::from(self.max_code())).round() as u32
    }

    /// The largest code, 2^bits − 1 (a range's maximum).
    pub fn max_code(&self) -> u32 {
        u32::MAX >> (32 - self.bits)
    }

    /// Whether the frame names an actuator (`<AxisNa>`).
    pub fn uses_actuators(&self) -> bool {
        self.items
            .iter()
            .any(|i| matches!(i, Item::Value(Placeholder::Actuator(_))))
    }

    /// The longest packet this template renders, bytes (decimal values at
    /// their most digits).
    pub fn max_len(&self) -> usize {
        let value = match self.encoding {
            Encoding::Binary => self.binary_len(),
            Encoding::Decimal => self.max_code().to_string().len(),
        };
        self.items
            .iter()
            .map(|i| match i {
                Item::Literal(l) => l.len(),
                Item::Value(_) => value,
            })
            .sum()
    }

    /// Whether the frame names a degree of freedom (`<Surge>` …).
    pub fn uses_dofs(&self) -> bool {
        self.items
            .iter()
            .any(|i| matches!(i, Item::Value(Placeholder::Dof(_))))
    }

    /// The bit depth, 1 to 32.
    pub fn bits(&self) -> u32 {
        self.bits
    }

    /// The encoding.
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// Reads a rendered packet back (for tests, tools and stand-in
    /// controllers): the literals must match byte for byte, a binary value
    /// takes ceil(bits/8) bytes, a decimal value all the digits from where
    /// it starts (leading zeros are accepted); each code must be at most
    /// [`Template::max_code`], and nothing may follow the frame.
    pub fn decode(&self, packet: &[u8]) -> Result<Decoded, TemplateError> {
        let mut pos = 0;
        let mut values = Vec::new();
        for item in &self.items {
            match item {
                Item::Literal(l) => {
                    for (k, &expected) in l.iter().enumerate() {
                        let offset = pos + k;
                        match packet.get(offset) {
                            None => return Err(TemplateError::ShortLiteral { offset, expected }),
                            Some(&got) if got != expected => {
                                return Err(TemplateError::Literal {
                                    offset,
                                    expected,
                                    got,
                                });
                            }
                            Some(_) => {}
                        }
                    }
                    pos += l.len();
                }
                Item::Value(placeholder) => {
                    let placeholder = *placeholder;
                    let rest = packet.get(pos..).unwrap_or_default();
                    let (code, len) = match self.encoding {
                        Encoding::Binary => {
                            let needed = self.binary_len();
                            let Some(bytes) = rest.get(..needed) else {
                                return Err(TemplateError::ShortValue {
                                    placeholder,
                                    offset: pos,
                                    needed,
                                    got: rest.len(),
                                });
                            };
                            let code = bytes.iter().fold(0u64, |c, &b| (c << 8) | u64::from(b));
                            (code, needed)
                        }
                        Encoding::Decimal => {
                            let len = rest.iter().take_while(|b| b.is_ascii_digit()).count();
                            if len == 0 {
                                return Err(TemplateError::NoDigits {
                                    placeholder,
                                    offset: pos,
                                });
                            }
                            let code = rest[..len].iter().fold(0u64, |c, &b| {
                                c.saturating_mul(10).saturating_add(u64::from(b - b'0'))
                            });
                            (code, len)
                        }
                    };
                    let max = self.max_code();
                    match u32::try_from(code) {
                        Ok(c) if c <= max => values.push((placeholder, c)),
                        _ => {
                            return Err(TemplateError::CodeRange {
                                placeholder,
                                offset: pos,
                                code,
                                max,
                            });
                        }
                    }
                    pos += len;
                }
            }
        }
        if pos < packet.len() {
            return Err(TemplateError::Trailing {
                offset: pos,
                count: packet.len() - pos,
            });
        }
        Ok(Decoded { values })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(actuators: [f64; 6]) -> Values {
        Values {
            dofs: [0.5; 6],
            actuators,
        }
    }

    fn rendered(t: &Template, v: &Values) -> Vec<u8> {
        let mut out = Vec::new();
        t.render(v, &mut out);
        out
    }

    fn parsed(frame: &str, bits: u32, encoding: Encoding) -> Template {
        Template::parse(frame, bits, encoding).expect("a valid template")
    }

    #[test]
    fn the_smc3_frame_at_10_bits_binary_is_byte_for_byte_what_smc3_reads() {
        let t = parsed("[A<Axis1a>][B<Axis2a>][C<Axis3a>]", 10, Encoding::Binary);
        let v = values([0.0, 0.5, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(
            rendered(&t, &v),
            [
                b'[', b'A', 0x00, 0x00, b']', //
                b'[', b'B', 0x02, 0x00, b']', //
                b'[', b'C', 0x03, 0xFF, b']',
            ]
        );
        assert!(t.uses_actuators());
        assert!(!t.uses_dofs());
        assert_eq!(
            (t.bits(), t.encoding(), t.max_code()),
            (10, Encoding::Binary, 1023)
        );
    }

    #[test]
    fn a_simhub_like_decimal_frame_is_text_with_cr_lf() {
        let t = parsed("NULLCAT,<Axis1>,<Axis2><13><10>", 8, Encoding::Decimal);
        let v = values([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(rendered(&t, &v), b"NULLCAT,0,255\r\n");
        let v = values([0.5, 0.25, 0.0, 0.0, 0.0, 0.0]);
        // round(127.5) = 128, round(63.75) = 64.
        assert_eq!(rendered(&t, &v), b"NULLCAT,128,64\r\n");
        // SimHub's spelling is the same placeholder as SimTools'.
        assert_eq!(
            t,
            parsed("NULLCAT,<Axis1a>,<Axis2a><13><10>", 8, Encoding::Decimal)
        );
    }

    #[test]
    fn dofs_render_in_their_order_and_are_named_as_written() {
        let t = parsed(
            "<Surge>;<Sway>;<Heave>;<Roll>;<Pitch>;<Yaw>",
            8,
            Encoding::Decimal,
        );
        let v = Values {
            dofs: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
            actuators: [0.0; 6],
        };
        // 255·u rounded: 0, 51, 102, 153, 204, 255.
        assert_eq!(rendered(&t, &v), b"0;51;102;153;204;255");
        assert!(t.uses_dofs());
        assert!(!t.uses_actuators());
        for (i, n) in DOF_NAMES.iter().enumerate() {
            assert_eq!(Placeholder::Dof(i).to_string(), format!("<{n}>"));
        }
        assert_eq!(Placeholder::Actuator(5).to_string(), "<Axis6a>");
    }

    #[test]
    fn literal_bytes_are_sent_as_written() {
        let t = parsed("<0><255><60>x>é<13><10>", 8, Encoding::Binary);
        assert_eq!(
            rendered(&t, &values([0.0; 6])),
            [0x00, 0xFF, b'<', b'x', b'>', 0xC3, 0xA9, 0x0D, 0x0A]
        );
        assert!(!t.uses_actuators() && !t.uses_dofs());
        // Leading zeros are a byte's decimal digits too.
        assert_eq!(
            rendered(&parsed("<007>", 8, Encoding::Binary), &values([0.0; 6])),
            [7]
        );
    }

    #[test]
    fn render_clears_the_buffer_it_reuses() {
        let t = parsed("<Axis1a>", 16, Encoding::Binary);
        let mut out = b"left over".to_vec();
        t.render(&values([1.0; 6]), &mut out);
        assert_eq!(out, [0xFF, 0xFF]);
    }

    #[test]
    fn codes_are_rounded_and_clamped_and_nan_is_the_middle() {
        let t = parsed("<Axis1a>", 10, Encoding::Binary);
        for (u, code) in [
            (0.0, 0),
            (0.5, 512),
            (1.0, 1023),
            (-0.5, 0),
            (1.5, 1023),
            (f64::NEG_INFINITY, 0),
            (f64::INFINITY, 1023),
            (f64::NAN, 512),
            (0.1, 102),    // 102.3
            (0.1005, 103), // 102.8115
        ] {
            assert_eq!(t.code(u), code, "{u}");
        }
        assert_eq!(rendered(&t, &values([f64::NAN; 6])), [0x02, 0x00]);
    }

    #[test]
    fn one_bit_is_one_byte_of_zero_or_one() {
        let t = parsed("<Axis1a><Axis2a><Axis3a>", 1, Encoding::Binary);
        assert_eq!(t.max_code(), 1);
        assert_eq!(
            rendered(&t, &values([0.0, 0.49, 1.0, 0.0, 0.0, 0.0])),
            [0, 0, 1]
        );
        // round(0.5) = 1, away from zero.
        assert_eq!(t.code(0.5), 1);
    }

    #[test]
    fn thirty_two_bits_are_four_bytes_up_to_u32_max() {
        let t = parsed("<Axis1a>", 32, Encoding::Binary);
        assert_eq!(t.max_code(), u32::MAX);
        assert_eq!(rendered(&t, &values([1.0; 6])), [0xFF; 4]);
        assert_eq!(rendered(&t, &values([0.5; 6])), [0x80, 0, 0, 0]);
        assert_eq!(rendered(&t, &values([0.0; 6])), [0; 4]);
        let d = parsed("<Axis1a>", 32, Encoding::Decimal);
        assert_eq!(rendered(&d, &values([1.0; 6])), b"4294967295");
    }

    #[test]
    fn a_binary_value_takes_ceil_bits_over_8_bytes() {
        for (bits, n) in [(1, 1), (8, 1), (9, 2), (16, 2), (17, 3), (24, 3), (25, 4)] {
            let t = parsed("<Axis1a>", bits, Encoding::Binary);
            assert_eq!(rendered(&t, &values([1.0; 6])).len(), n, "{bits}");
        }
        let t = parsed("<Axis1a>", 24, Encoding::Binary);
        assert_eq!(rendered(&t, &values([1.0; 6])), [0xFF, 0xFF, 0xFF]);
        // round(0.5 · 0xFFFFFF) = 0x800000 (motion4sim's Direct mode floors instead).
        assert_eq!(rendered(&t, &values([0.5; 6])), [0x80, 0x00, 0x00]);
    }

    #[test]
    fn bad_frames_are_refused_with_what_and_where() {
        let e = |frame: &str| Template::parse(frame, 10, Encoding::Binary);
        assert_eq!(e(""), Err(TemplateError::Empty));
        assert_eq!(
            e("ab<Foo>"),
            Err(TemplateError::Unknown {
                name: "Foo".into(),
                offset: 2
            })
        );
        assert_eq!(
            e("<Foo>").map_err(|e| e.to_string()),
            Err(format!(
                "unknown placeholder <Foo> at byte 0; known: {KNOWN}"
            ))
        );
        for (frame, name, offset) in [
            ("<>", "", 0),
            ("x<axis1a>", "axis1a", 1),
            ("<Axis7a>", "Axis7a", 0),
            ("<Axis0>", "Axis0", 0),
            ("<Axis1b>", "Axis1b", 0),
            ("<surge>", "surge", 0),
            ("<-1>", "-1", 0),
            ("<+1>", "+1", 0),
            ("<1 >", "1 ", 0),
        ] {
            assert_eq!(
                e(frame),
                Err(TemplateError::Unknown {
                    name: name.into(),
                    offset
                }),
                "{frame}"
            );
        }
        assert_eq!(
            e("ab<Axis1a"),
            Err(TemplateError::Unterminated { offset: 2 })
        );
        assert_eq!(
            e("1 < 2 <Axis1a>"),
            Err(TemplateError::Unterminated { offset: 2 })
        );
        assert_eq!(e("<"), Err(TemplateError::Unterminated { offset: 0 }));
        assert_eq!(
            e("é<256>"),
            Err(TemplateError::ByteRange {
                digits: "256".into(),
                offset: 2
            })
        );
        assert_eq!(
            e("<99999999999999999999999>"),
            Err(TemplateError::ByteRange {
                digits: "99999999999999999999999".into(),
                offset: 0
            })
        );
        assert_eq!(
            e("<256>").map_err(|e| e.to_string()),
            Err("byte <256> at byte 0 is out of range: 0 to 255".to_owned())
        );
    }

    #[test]
    fn a_bit_depth_outside_1_to_32_is_refused() {
        for bits in [0, 33, u32::MAX] {
            assert_eq!(
                Template::parse("<Axis1a>", bits, Encoding::Binary),
                Err(TemplateError::BitDepth(bits))
            );
        }
        assert_eq!(
            TemplateError::BitDepth(33).to_string(),
            "bit depth 33: 1 to 32 bits"
        );
    }

    #[test]
    fn a_decimal_value_followed_directly_by_a_digit_or_a_value_is_refused() {
        let d = |frame: &str| Template::parse(frame, 10, Encoding::Decimal);
        assert_eq!(
            d("A,<Axis1>0"),
            Err(TemplateError::DecimalBeforeDigit {
                placeholder: Placeholder::Actuator(0),
                offset: 2,
                digit: '0'
            })
        );
        assert_eq!(
            d("<Roll><57>"),
            Err(TemplateError::DecimalBeforeDigit {
                placeholder: Placeholder::Dof(3),
                offset: 0,
                digit: '9'
            })
        );
        assert_eq!(
            d(",<Axis2a><Yaw>,"),
            Err(TemplateError::DecimalBeforeValue {
                placeholder: Placeholder::Actuator(1),
                offset: 1,
                next: Placeholder::Dof(5)
            })
        );
        assert_eq!(
            d("<Axis2a><Yaw>").map_err(|e| e.to_string()),
            Err(
                "<Axis2a> at byte 0 is followed directly by <Yaw>: in a decimal frame \
                 the two could not be told apart; put a separator between them"
                    .to_owned()
            )
        );
        // A digit before a value, and the same frames in binary, are fine.
        assert!(d("1<Axis1>,2<Axis2>").is_ok());
        assert!(Template::parse("<Axis1><Axis2>0", 10, Encoding::Binary).is_ok());
    }

    #[test]
    fn encodings_are_read_by_name() {
        assert_eq!("binary".parse(), Ok(Encoding::Binary));
        assert_eq!("decimal".parse(), Ok(Encoding::Decimal));
        assert_eq!(
            "Binary".parse::<Encoding>(),
            Err(TemplateError::Encoding("Binary".into()))
        );
        assert_eq!(
            "hex".parse::<Encoding>().map_err(|e| e.to_string()),
            Err("encoding \"hex\": binary or decimal".to_owned())
        );
        for e in [Encoding::Binary, Encoding::Decimal] {
            assert_eq!(e.to_string().parse(), Ok(e));
        }
    }

    #[test]
    fn a_rendered_packet_decodes_to_its_codes() {
        let v = Values {
            dofs: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5],
            actuators: [0.6, 0.7, 0.8, 0.9, 1.0, 0.25],
        };
        for (frame, encoding) in [
            ("[A<Axis1a>][B<Axis2a>][C<Axis3a>]", Encoding::Binary),
            (
                "<255><Surge><Yaw><Axis6a><Axis1a><Surge><13><10>",
                Encoding::Binary,
            ),
            (
                "NULLCAT,<Axis1>,<Axis2>,<Pitch>,<Axis6><13><10>",
                Encoding::Decimal,
            ),
            ("<Axis5a>", Encoding::Decimal),
        ] {
            for bits in [1, 7, 8, 10, 16, 24, 31, 32] {
                let t = parsed(frame, bits, encoding);
                let packet = rendered(&t, &v);
                let decoded = t.decode(&packet).expect("our own packet");
                let mut again = Vec::new();
                for (p, code) in &decoded.values {
                    assert_eq!(*code, t.code(p.fraction(&v)), "{frame} {bits}");
                    again.push(*p);
                }
                let named: Vec<_> = t
                    .items
                    .iter()
                    .filter_map(|i| match i {
                        Item::Value(p) => Some(*p),
                        Item::Literal(_) => None,
                    })
                    .collect();
                assert_eq!(again, named);
            }
        }
        let t = parsed("[A<Axis1a>][B<Axis2a>]", 10, Encoding::Binary);
        assert_eq!(
            t.decode(b"[A\x01\x02][B\x03\xFF]"),
            Ok(Decoded {
                values: vec![
                    (Placeholder::Actuator(0), 0x102),
                    (Placeholder::Actuator(1), 1023)
                ]
            })
        );
        let t = parsed("N,<Axis1>,<Heave>;", 10, Encoding::Decimal);
        assert_eq!(
            t.decode(b"N,0012,1023;"),
            Ok(Decoded {
                values: vec![(Placeholder::Actuator(0), 12), (Placeholder::Dof(2), 1023)]
            })
        );
    }

    #[test]
    fn a_packet_that_does_not_fit_the_frame_is_refused_with_what_and_where() {
        let b = parsed("[A<Axis1a>]<13>", 10, Encoding::Binary);
        assert_eq!(
            b.decode(b"[B\x00\x00]\r"),
            Err(TemplateError::Literal {
                offset: 1,
                expected: b'A',
                got: b'B'
            })
        );
        assert_eq!(
            b.decode(b"[A\x00"),
            Err(TemplateError::ShortValue {
                placeholder: Placeholder::Actuator(0),
                offset: 2,
                needed: 2,
                got: 1
            })
        );
        assert_eq!(
            b.decode(b"[A\x00\x00]"),
            Err(TemplateError::ShortLiteral {
                offset: 5,
                expected: 0x0D
            })
        );
        assert_eq!(
            b.decode(b"[A\x04\x00]\r"),
            Err(TemplateError::CodeRange {
                placeholder: Placeholder::Actuator(0),
                offset: 2,
                code: 1024,
                max: 1023
            })
        );
        assert_eq!(
            b.decode(b"[A\x00\x00]\r\n\n"),
            Err(TemplateError::Trailing {
                offset: 6,
                count: 2
            })
        );
        assert_eq!(
            b.decode(b"").map(|_| ()),
            Err(TemplateError::ShortLiteral {
                offset: 0,
                expected: b'['
            })
        );

        let d = parsed("N,<Axis1>,<Sway>", 10, Encoding::Decimal);
        assert_eq!(
            d.decode(b"N,,5"),
            Err(TemplateError::NoDigits {
                placeholder: Placeholder::Actuator(0),
                offset: 2
            })
        );
        assert_eq!(
            d.decode(b"N,5,"),
            Err(TemplateError::NoDigits {
                placeholder: Placeholder::Dof(1),
                offset: 4
            })
        );
        assert_eq!(
            d.decode(b"N,5,1024"),
            Err(TemplateError::CodeRange {
                placeholder: Placeholder::Dof(1),
                offset: 4,
                code: 1024,
                max: 1023
            })
        );
        assert_eq!(
            d.decode(b"N,99999999999999999999999,1"),
            Err(TemplateError::CodeRange {
                placeholder: Placeholder::Actuator(0),
                offset: 2,
                code: u64::MAX,
                max: 1023
            })
        );
        assert_eq!(
            d.decode(b"N,5,7x"),
            Err(TemplateError::Trailing {
                offset: 5,
                count: 1
            })
        );
        assert_eq!(
            TemplateError::Literal {
                offset: 1,
                expected: b'A',
                got: b'B'
            }
            .to_string(),
            "byte 1: 41 expected (the frame's literal), got 42"
        );
    }
}
