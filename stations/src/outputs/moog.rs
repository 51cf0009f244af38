//! The Moog 6DOF2000E-class controller's DOF-mode packets over UDP (issue
//! 18; the output thread and its state machine come next). Sources: the
//! issue's layout, and the MCIS project's `MOOG6DOF2000E.h` and
//! `MCIS_MB_interface.cpp` (E. Loewenthal, 2018, BSD-3; its `DOFpacket` and
//! `DOFresponse` with `static_assert`s of 32 and 40 bytes, the fields in this
//! order). Everything is big-endian (network order).
//!
//! Command, 32 bytes: the motion command word (MCW, u32), then f32 roll,
//! pitch, heave, surge, yaw, lateral (rad, m), then a spare u32 (zero).
//!
//! Response, 40 bytes: latched fault data (u32), discrete I/O (u32), the
//! machine state word (u32, the state in its low nibble), then the six
//! feedback values as f32 in the command's order, then a spare u32.
//! Unconfirmed (no manual here): the meaning of the other bits of the state
//! word and of the fault and I/O words; they are kept raw.

/// Motion command words.
pub mod mcw {
    /// Disable.
    pub const DISABLE: u32 = 220;
    /// Park.
    pub const PARK: u32 = 210;
    /// Engage.
    pub const ENGAGE: u32 = 180;
    /// Start.
    pub const START: u32 = 175;
    /// Actuator-length mode.
    pub const LENGTH_MODE: u32 = 172;
    /// DOF mode.
    pub const DOF_MODE: u32 = 170;
    /// Reset (after a fault).
    pub const RESET: u32 = 160;
    /// Inhibit.
    pub const INHIBIT: u32 = 150;
    /// MDA (washout in the controller) mode.
    pub const MDA_MODE: u32 = 140;
    /// A new position (DOF mode).
    pub const NEW_POSITION: u32 = 130;
}

/// The command's length, bytes.
pub const COMMAND_LEN: usize = 32;
/// The response's length, bytes.
pub const RESPONSE_LEN: usize = 40;

/// The six DOFs in the packets' order: roll, pitch, heave, surge, yaw,
/// lateral (rad, m).
pub type Dofs = [f32; 6];

/// A command packet.
pub fn command(mcw: u32, dofs: &Dofs) -> [u8; COMMAND_LEN] {
    let mut b = [0u8; COMMAND_LEN];
    b[..4].copy_from_slice(&mcw.to_be_bytes());
    for (i, v) in dofs.iter().enumerate() {
        b[4 + 4 * i..8 + 4 * i].copy_from_slice(&v.to_be_bytes());
    }
    b
}

/// The controller's machine state (the state word's low nibble).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MachineState {
    /// 0.
    PowerUp,
    /// 1.
    Idle,
    /// 2.
    Standby,
    /// 3.
    Engaged,
    /// 7.
    Parking,
    /// 8, 9, 10: the fault states, with the nibble.
    Fault(u8),
    /// 11.
    Disabled,
    /// 12.
    Inhibited,
    /// Any other nibble (4, 5, 6, 13-15: not in the list).
    Other(u8),
}

impl MachineState {
    /// The state of a state word.
    pub fn of_word(word: u32) -> Self {
        match (word & 0xf) as u8 {
            0 => Self::PowerUp,
            1 => Self::Idle,
            2 => Self::Standby,
            3 => Self::Engaged,
            7 => Self::Parking,
            n @ 8..=10 => Self::Fault(n),
            11 => Self::Disabled,
            12 => Self::Inhibited,
            n => Self::Other(n),
        }
    }
}

/// A response packet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// Latched fault data, raw.
    pub latched_faults: u32,
    /// Discrete I/O, raw.
    pub discrete_io: u32,
    /// The machine state word, raw.
    pub state_word: u32,
    /// The feedback in the command's order.
    pub feedback: Dofs,
}

/// Why a datagram is not a response.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ResponseError {
    /// Not 40 bytes.
    #[error("a Moog response is 40 bytes, this datagram {0}")]
    Length(usize),
    /// A feedback value is not a finite number.
    #[error("Moog response: feedback {0} is not finite")]
    NotFinite(usize),
}

impl Response {
    /// Parses a datagram.
    pub fn parse(b: &[u8]) -> Result<Self, ResponseError> {
        if b.len() != RESPONSE_LEN {
            return Err(ResponseError::Length(b.len()));
        }
        let word = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        let mut feedback = [0f32; 6];
        for (k, f) in feedback.iter_mut().enumerate() {
            *f = f32::from_bits(word(12 + 4 * k));
            if !f.is_finite() {
                return Err(ResponseError::NotFinite(k));
            }
        }
        Ok(Self {
            latched_faults: word(0),
            discrete_io: word(4),
            state_word: word(8),
            feedback,
        })
    }

    /// The machine state.
    pub fn state(&self) -> MachineState {
        MachineState::of_word(self.state_word)
    }

    /// The packet's bytes (what a stand-in controller sends).
    pub fn to_bytes(&self) -> [u8; RESPONSE_LEN] {
        let mut b = [0u8; RESPONSE_LEN];
        b[..4].copy_from_slice(&self.latched_faults.to_be_bytes());
        b[4..8].copy_from_slice(&self.discrete_io.to_be_bytes());
        b[8..12].copy_from_slice(&self.state_word.to_be_bytes());
        for (k, v) in self.feedback.iter().enumerate() {
            b[12 + 4 * k..16 + 4 * k].copy_from_slice(&v.to_be_bytes());
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_is_the_word_six_big_endian_floats_and_a_zero_spare() {
        let b = command(mcw::NEW_POSITION, &[0.1, -0.2, 0.3, 1.0, -1.0, 0.5]);
        assert_eq!(b[..4], [0, 0, 0, 130]);
        // 0.1f32 = 0x3dcccccd, -0.2f32 = 0xbe4ccccd, 1.0 = 0x3f800000.
        assert_eq!(b[4..8], [0x3d, 0xcc, 0xcc, 0xcd]);
        assert_eq!(b[8..12], [0xbe, 0x4c, 0xcc, 0xcd]);
        assert_eq!(b[16..20], [0x3f, 0x80, 0, 0]);
        assert_eq!(b[28..], [0, 0, 0, 0]);
        assert_eq!(command(mcw::DISABLE, &[0.0; 6])[3], 220);
    }

    #[test]
    fn a_response_reads_back_and_its_state_is_the_low_nibble() {
        let r = Response {
            latched_faults: 0x0102_0304,
            discrete_io: 7,
            state_word: 0xabc0_0013,
            feedback: [0.25, -0.5, 0.125, 2.0, -2.0, 1.5],
        };
        let b = r.to_bytes();
        assert_eq!(b[..4], [1, 2, 3, 4]);
        assert_eq!(b[36..], [0, 0, 0, 0]);
        assert_eq!(Response::parse(&b), Ok(r));
        assert_eq!(r.state(), MachineState::Engaged);
        for (n, s) in [
            (0, MachineState::PowerUp),
            (1, MachineState::Idle),
            (2, MachineState::Standby),
            (7, MachineState::Parking),
            (9, MachineState::Fault(9)),
            (11, MachineState::Disabled),
            (12, MachineState::Inhibited),
            (5, MachineState::Other(5)),
        ] {
            assert_eq!(MachineState::of_word(0xfff0 | n), s);
        }
    }

    #[test]
    fn garbage_is_refused_with_what_is_wrong() {
        assert_eq!(Response::parse(&[0; 39]), Err(ResponseError::Length(39)));
        let mut b = Response {
            latched_faults: 0,
            discrete_io: 0,
            state_word: 3,
            feedback: [0.0; 6],
        }
        .to_bytes();
        b[20..24].copy_from_slice(&f32::NAN.to_be_bytes());
        assert_eq!(Response::parse(&b), Err(ResponseError::NotFinite(2)));
    }
}
