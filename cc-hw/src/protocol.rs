//! The module protocol: addresses, register map, frame format, checksum and sequence numbers.
//!
//! Every origami module is an I2C target (the dissertation's ATmega boards, section 2.2); the
//! host is the controller. One exchange is an I2C `write_read`: the host writes a **request
//! frame**, then reads the module's **response frame** of a length fixed by the register. A
//! broadcast ([`Register::Stop`] only) is a plain write to the general-call address `0x00`.
//!
//! # Addresses
//! A 7-bit address has 128 codes, the number the dissertation counts (Table 2.3). The I2C
//! specification reserves `0x00–0x07` (general call, START byte, CBUS, other bus formats,
//! Hs-mode controller codes) and `0x78–0x7F` (10-bit addressing, device ID), so **one bus
//! addresses at most 112 modules** ([`USABLE_ADDRESSES`], `0x08..=0x77`), fewer if other
//! targets (a magnetometer breakout, chapter 4) share it.
//!
//! # Request frame (host → module)
//! | byte | field |
//! | --- | --- |
//! | 0 | register ([`Register`]) |
//! | 1 | sequence number: `1..=255` for commands, `0` for reads |
//! | 2 | payload length `n` (must equal the register's request length) |
//! | 3 .. 3+n | payload, little-endian |
//! | 3+n | CRC-8 over the address byte `addr << 1` and bytes `0 .. 3+n` |
//!
//! A request is one I2C write and must be exactly `4 + n` bytes long. The checksum sits
//! where the length byte says, so without that rule a corrupted length byte would move it
//! onto a payload byte, which matches by chance once in 256 frames.
//!
//! # Response frame (module → host)
//! | byte | field |
//! | --- | --- |
//! | 0 | sequence number of the request, echoed |
//! | 1 | [`Reply`] code: acknowledged, duplicate, or why it was refused |
//! | 2 | status flags ([`flags`]) |
//! | 3 .. 3+m | payload (`m` fixed per register), little-endian |
//! | 3+m | CRC-8 over the address byte `addr << 1 | 1` and bytes `0 .. 3+m` |
//!
//! The checksum is CRC-8 with polynomial `0x07`, initial value 0 (`CRC_8_SMBUS`, the SMBus
//! packet-error code), computed with the `crc` crate. Including the address byte catches a
//! frame delivered to the wrong module.
//!
//! # Register map
//! | reg | name | request payload | response payload | kind |
//! | --- | --- | --- | --- | --- |
//! | `0x01` | [`Register::Identify`] | – | magic `0xCC`, protocol version, tendons, hardware generation | read |
//! | `0x02` | [`Register::Status`] | – | fault code, last command seq, touch bits, 0, commands executed (u16) | read |
//! | `0x10` | [`Register::Targets`] | 3 × i32 encoder counts | – | command |
//! | `0x11` | [`Register::Stop`] | – | – | command, broadcast |
//! | `0x12` | [`Register::ClearFaults`] | – | – | command |
//! | `0x13` | [`Register::Watchdog`] | u16 timeout, ms (0 = off) | – | command |
//! | `0x14` | [`Register::SetAddress`] | new 7-bit address | – | command; answered at the old address, in force after |
//! | `0x20` | [`Register::Encoders`] | – | 3 × i32 counts | read |
//! | `0x21` | [`Register::Magnetometer`] | – | 3 × i32 field, nT, sensor frame | read |
//!
//! # Sequence numbers
//! The host numbers every command `1, 2, …, 255, 1, …` per module and **reuses the number
//! when it retries**. A module executes a command whose number differs from the last one it
//! executed and acknowledges it ([`Reply::Ok`]); a repeat of the last number is acknowledged
//! as [`Reply::Duplicate`] without executing it again, so a retry after a lost
//! acknowledgement cannot move a motor twice. A number other than last + 1 sets
//! [`flags::SEQ_GAP`]: a command the host gave up on never arrived. Reads use number 0 and
//! change nothing.

use crc::{CRC_8_SMBUS, Crc};

/// CRC-8/SMBUS: polynomial `0x07`, init 0, no reflection.
pub const CRC8: Crc<u8> = Crc::<u8>::new(&CRC_8_SMBUS);

/// The general-call address, used for the broadcast stop.
pub const GENERAL_CALL: u8 = 0x00;

/// First usable 7-bit target address.
pub const FIRST_ADDRESS: u8 = 0x08;
/// Last usable 7-bit target address.
pub const LAST_ADDRESS: u8 = 0x77;
/// Codes a 7-bit address has (the dissertation's "128 devices").
pub const ADDRESS_CODES: usize = 128;
/// Addresses one bus can give modules once the reserved ones are excluded: 112.
pub const USABLE_ADDRESSES: usize = (LAST_ADDRESS - FIRST_ADDRESS + 1) as usize;

/// First byte of the [`Register::Identify`] payload.
pub const MAGIC: u8 = 0xCC;
/// Protocol version in the [`Register::Identify`] payload.
pub const PROTOCOL_VERSION: u8 = 1;

/// Header bytes of a frame before the payload.
pub const HEADER: usize = 3;
/// Longest payload of any register.
pub const MAX_PAYLOAD: usize = 12;
/// Longest frame: header, payload, CRC.
pub const MAX_FRAME: usize = HEADER + MAX_PAYLOAD + 1;

/// True for a usable 7-bit target address (`0x08..=0x77`).
pub fn is_usable_address(address: u8) -> bool {
    (FIRST_ADDRESS..=LAST_ADDRESS).contains(&address)
}

/// The registers of a module (see the module docs for the map).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Register {
    /// Who is there: magic, protocol version, tendons, hardware generation.
    Identify = 0x01,
    /// Fault code, last executed command number, touch bits, commands executed.
    Status = 0x02,
    /// Motor position targets, encoder counts.
    Targets = 0x10,
    /// Hold the present position (also by broadcast).
    Stop = 0x11,
    /// Clear a latched fault.
    ClearFaults = 0x12,
    /// Set the watchdog timeout.
    Watchdog = 0x13,
    /// Move the module to another address (identical boards leave the factory at one
    /// address; the host gives each its own, one at a time).
    SetAddress = 0x14,
    /// Encoder counts.
    Encoders = 0x20,
    /// Magnetometer field, nT.
    Magnetometer = 0x21,
}

impl Register {
    /// Every register.
    pub const ALL: [Self; 9] = [
        Self::Identify,
        Self::Status,
        Self::Targets,
        Self::Stop,
        Self::ClearFaults,
        Self::Watchdog,
        Self::SetAddress,
        Self::Encoders,
        Self::Magnetometer,
    ];

    /// The register with this code.
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|r| *r as u8 == code)
    }

    /// Request payload length, bytes.
    pub const fn request_len(self) -> usize {
        match self {
            Self::Targets => 12,
            Self::Watchdog => 2,
            Self::SetAddress => 1,
            _ => 0,
        }
    }

    /// Response payload length, bytes.
    pub const fn response_len(self) -> usize {
        match self {
            Self::Identify => 4,
            Self::Status => 6,
            Self::Encoders | Self::Magnetometer => 12,
            _ => 0,
        }
    }

    /// True for registers that change the module's state (numbered, acknowledged commands).
    pub const fn is_command(self) -> bool {
        matches!(
            self,
            Self::Targets | Self::Stop | Self::ClearFaults | Self::Watchdog | Self::SetAddress
        )
    }
}

/// Reply code in byte 1 of a response.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Reply {
    /// Executed (commands) or answered (reads).
    Ok = 0x00,
    /// Repeat of the last executed command: acknowledged, not executed again.
    Duplicate = 0x01,
    /// The request failed its checksum; nothing was executed.
    BadChecksum = 0x80,
    /// Unknown register.
    UnknownRegister = 0x81,
    /// Payload length does not match the register.
    BadLength = 0x82,
    /// A fault is latched; motion commands are refused until `ClearFaults`.
    Faulted = 0x83,
    /// Targets outside the module's travel, or a reserved address.
    OutOfTravel = 0x84,
}

impl Reply {
    /// The reply with this code.
    pub fn from_code(code: u8) -> Option<Self> {
        [
            Self::Ok,
            Self::Duplicate,
            Self::BadChecksum,
            Self::UnknownRegister,
            Self::BadLength,
            Self::Faulted,
            Self::OutOfTravel,
        ]
        .into_iter()
        .find(|r| *r as u8 == code)
    }

    /// True for [`Self::Ok`] and [`Self::Duplicate`].
    pub fn is_ack(self) -> bool {
        matches!(self, Self::Ok | Self::Duplicate)
    }
}

/// Status flags in byte 2 of every response.
pub mod flags {
    /// Holding the present position (stopped, watchdog expired, or fault).
    pub const HOLDING: u8 = 1 << 0;
    /// The watchdog expired since the last command.
    pub const WATCHDOG_EXPIRED: u8 = 1 << 1;
    /// A stop command (direct or broadcast) is in force.
    pub const STOPPED: u8 = 1 << 2;
    /// A fault is latched (see the fault code in [`super::Register::Status`]).
    pub const FAULT: u8 = 1 << 3;
    /// A command number was skipped since the last `ClearFaults`.
    pub const SEQ_GAP: u8 = 1 << 4;
    /// A request with a bad checksum was received since the last `ClearFaults`.
    pub const BAD_FRAME_SEEN: u8 = 1 << 5;
}

/// Fault codes in the [`Register::Status`] payload.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum FaultCode {
    /// No fault.
    None = 0,
    /// A motor drew near-stall current without moving.
    Stall = 1,
    /// A motor was driven hard with low current but its encoder did not change.
    EncoderStuck = 2,
}

impl FaultCode {
    /// The fault with this code; unknown codes read as `None`.
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::None),
            1 => Some(Self::Stall),
            2 => Some(Self::EncoderStuck),
            _ => None,
        }
    }
}

/// Why a frame could not be decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FrameError {
    /// Shorter than its header and checksum, or than its declared payload.
    #[error("frame of {got} bytes is too short (need {need})")]
    Truncated {
        /// Bytes needed.
        need: usize,
        /// Bytes received.
        got: usize,
    },
    /// The checksum does not match.
    #[error("checksum {got:#04x} does not match {expected:#04x}")]
    Checksum {
        /// Computed checksum.
        expected: u8,
        /// Received checksum.
        got: u8,
    },
    /// The payload is longer than any register's.
    #[error("payload of {len} bytes exceeds {MAX_PAYLOAD}")]
    TooLong {
        /// Declared payload length.
        len: usize,
    },
    /// A request longer than its declared payload (a corrupted length byte, or trailing
    /// bytes).
    #[error("request of {got} bytes is longer than its length byte declares ({need})")]
    Overlong {
        /// Bytes the length byte declares (header, payload and checksum).
        need: usize,
        /// Bytes received.
        got: usize,
    },
}

/// A fixed-capacity frame buffer (no allocation on the hot path).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frame {
    bytes: [u8; MAX_FRAME],
    len: usize,
}

impl Frame {
    /// The encoded bytes.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }

    /// Mutable encoded bytes (fault injection flips bits here).
    pub fn as_mut_bytes(&mut self) -> &mut [u8] {
        &mut self.bytes[..self.len]
    }
}

fn crc_with_address(address_byte: u8, body: &[u8]) -> u8 {
    let mut d = CRC8.digest();
    d.update(&[address_byte]);
    d.update(body);
    d.finalize()
}

/// Encodes a request to `address` (7-bit).
///
/// # Errors
/// [`FrameError::TooLong`] for a payload above [`MAX_PAYLOAD`].
pub fn encode_request(
    address: u8,
    register: u8,
    seq: u8,
    payload: &[u8],
) -> Result<Frame, FrameError> {
    encode(address << 1, [register, seq], payload)
}

/// Encodes a response from `address` (7-bit).
///
/// # Errors
/// [`FrameError::TooLong`] for a payload above [`MAX_PAYLOAD`].
pub fn encode_response(
    address: u8,
    seq: u8,
    reply: Reply,
    status_flags: u8,
    payload: &[u8],
) -> Result<Frame, FrameError> {
    // The response header is [seq, reply, flags]; the length is implied by the register.
    if payload.len() > MAX_PAYLOAD {
        return Err(FrameError::TooLong { len: payload.len() });
    }
    let mut bytes = [0u8; MAX_FRAME];
    bytes[0] = seq;
    bytes[1] = reply as u8;
    bytes[2] = status_flags;
    bytes[HEADER..HEADER + payload.len()].copy_from_slice(payload);
    let n = HEADER + payload.len();
    bytes[n] = crc_with_address((address << 1) | 1, &bytes[..n]);
    Ok(Frame { bytes, len: n + 1 })
}

fn encode(address_byte: u8, head: [u8; 2], payload: &[u8]) -> Result<Frame, FrameError> {
    if payload.len() > MAX_PAYLOAD {
        return Err(FrameError::TooLong { len: payload.len() });
    }
    let mut bytes = [0u8; MAX_FRAME];
    bytes[0] = head[0];
    bytes[1] = head[1];
    // Bounded by MAX_PAYLOAD above, so the cast cannot truncate.
    bytes[2] = payload.len() as u8;
    bytes[HEADER..HEADER + payload.len()].copy_from_slice(payload);
    let n = HEADER + payload.len();
    bytes[n] = crc_with_address(address_byte, &bytes[..n]);
    Ok(Frame { bytes, len: n + 1 })
}

/// A decoded request.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Request<'a> {
    /// Register code (may be unknown).
    pub register: u8,
    /// Sequence number.
    pub seq: u8,
    /// Payload bytes.
    pub payload: &'a [u8],
}

/// Decodes a request received at `address_byte` (`addr << 1`, or `0x00` for a broadcast).
/// `bytes` is the whole I2C write: it must be exactly as long as the length byte declares.
///
/// # Errors
/// [`FrameError::Truncated`], [`FrameError::TooLong`], [`FrameError::Overlong`] or
/// [`FrameError::Checksum`].
pub fn decode_request(address_byte: u8, bytes: &[u8]) -> Result<Request<'_>, FrameError> {
    if bytes.len() < HEADER + 1 {
        return Err(FrameError::Truncated {
            need: HEADER + 1,
            got: bytes.len(),
        });
    }
    let n = bytes[2] as usize;
    if n > MAX_PAYLOAD {
        return Err(FrameError::TooLong { len: n });
    }
    let need = HEADER + n + 1;
    if bytes.len() < need {
        return Err(FrameError::Truncated {
            need,
            got: bytes.len(),
        });
    }
    // Without this a flipped length bit would move the checksum onto a payload byte, which
    // matches by chance once in 256 frames.
    if bytes.len() > need {
        return Err(FrameError::Overlong {
            need,
            got: bytes.len(),
        });
    }
    let expected = crc_with_address(address_byte, &bytes[..HEADER + n]);
    let got = bytes[HEADER + n];
    if expected != got {
        return Err(FrameError::Checksum { expected, got });
    }
    Ok(Request {
        register: bytes[0],
        seq: bytes[1],
        payload: &bytes[HEADER..HEADER + n],
    })
}

/// A decoded response.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Response<'a> {
    /// Echoed sequence number.
    pub seq: u8,
    /// Reply code byte (see [`Reply::from_code`]).
    pub reply: u8,
    /// Status flags ([`flags`]).
    pub flags: u8,
    /// Payload bytes.
    pub payload: &'a [u8],
}

/// Decodes a response from `address` (7-bit) whose payload has `payload_len` bytes.
///
/// # Errors
/// [`FrameError::Truncated`] or [`FrameError::Checksum`].
pub fn decode_response(
    address: u8,
    bytes: &[u8],
    payload_len: usize,
) -> Result<Response<'_>, FrameError> {
    let need = HEADER + payload_len + 1;
    if bytes.len() < need {
        return Err(FrameError::Truncated {
            need,
            got: bytes.len(),
        });
    }
    let n = HEADER + payload_len;
    let expected = crc_with_address((address << 1) | 1, &bytes[..n]);
    if expected != bytes[n] {
        return Err(FrameError::Checksum {
            expected,
            got: bytes[n],
        });
    }
    Ok(Response {
        seq: bytes[0],
        reply: bytes[1],
        flags: bytes[2],
        payload: &bytes[HEADER..n],
    })
}

/// Three little-endian i32 values.
pub fn encode_i32x3(v: [i32; 3]) -> [u8; 12] {
    let mut out = [0u8; 12];
    for (chunk, x) in out.chunks_exact_mut(4).zip(v) {
        chunk.copy_from_slice(&x.to_le_bytes());
    }
    out
}

/// Reads three little-endian i32 values from the first 12 bytes (zeros if shorter).
pub fn decode_i32x3(bytes: &[u8]) -> [i32; 3] {
    let mut out = [0i32; 3];
    for (o, chunk) in out.iter_mut().zip(bytes.chunks_exact(4)) {
        *o = i32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]);
    }
    out
}

/// The next command number after `seq`: `1..=255`, skipping the read number 0.
pub fn next_seq(seq: u8) -> u8 {
    if seq == 255 { 1 } else { seq + 1 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_matches_the_smbus_check_value() {
        // CRC-8/SMBUS check value for "123456789" is 0xF4 (reveng catalogue).
        assert_eq!(CRC8.checksum(b"123456789"), 0xF4);
    }

    #[test]
    fn reserved_addresses_leave_112() {
        let usable = (0u8..128).filter(|a| is_usable_address(*a)).count();
        assert_eq!(usable, USABLE_ADDRESSES);
        assert_eq!(usable, 112);
        assert!(!is_usable_address(0x07) && !is_usable_address(0x78));
    }

    #[test]
    fn seq_skips_zero() {
        assert_eq!(next_seq(255), 1);
        assert_eq!(next_seq(1), 2);
    }
}
