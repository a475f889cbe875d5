//! Frames: golden bytes, round trips, and detection of corrupted or misrouted frames.

use crate::crc8_bitwise;
use cc_hw::protocol::*;
use proptest::prelude::*;

#[test]
fn targets_frame_has_the_documented_layout() {
    let f = encode_request(
        0x10,
        Register::Targets as u8,
        1,
        &encode_i32x3([1, -1, 256]),
    )
    .unwrap();
    let body = [
        0x10, 0x01, 12, 1, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF, 0, 1, 0, 0,
    ];
    let mut with_addr = vec![0x20];
    with_addr.extend_from_slice(&body);
    let mut expect = body.to_vec();
    expect.push(crc8_bitwise(&with_addr));
    assert_eq!(f.as_bytes(), &expect[..]);
}

#[test]
fn response_checksum_covers_the_read_address() {
    let f = encode_response(0x10, 7, Reply::Ok, flags::HOLDING, &[]).unwrap();
    assert_eq!(f.as_bytes()[..3], [7, 0, flags::HOLDING]);
    assert_eq!(f.as_bytes()[3], crc8_bitwise(&[0x21, 7, 0, flags::HOLDING]));
    // The same bytes read from another address fail the check.
    assert!(decode_response(0x11, f.as_bytes(), 0).is_err());
    assert!(decode_response(0x10, f.as_bytes(), 0).is_ok());
}

#[test]
fn every_register_has_a_unique_code_and_fits_a_frame() {
    for r in Register::ALL {
        assert_eq!(Register::from_code(r as u8), Some(r));
        assert!(r.request_len() <= MAX_PAYLOAD && r.response_len() <= MAX_PAYLOAD);
    }
    assert_eq!(Register::from_code(0x7E), None);
}

#[test]
fn truncated_and_oversized_frames_are_errors_not_panics() {
    assert!(matches!(
        decode_request(0x20, &[]),
        Err(FrameError::Truncated { .. })
    ));
    assert!(matches!(
        decode_request(0x20, &[0x10, 1, 12, 0]),
        Err(FrameError::Truncated { .. })
    ));
    assert!(matches!(
        decode_request(0x20, &[0x10, 1, 200, 0]),
        Err(FrameError::TooLong { .. })
    ));
    assert!(encode_request(0x10, 0x10, 1, &[0; 13]).is_err());
    assert!(decode_response(0x10, &[1, 2], 0).is_err());
    let f = encode_request(0x10, Register::Stop as u8, 1, &[]).unwrap();
    let mut long = f.as_bytes().to_vec();
    long.push(0);
    assert!(matches!(
        decode_request(0x10 << 1, &long),
        Err(FrameError::Overlong { need: 4, got: 5 })
    ));
}

/// The case proptest found: bit 2 of the length byte turns 12 into 8, and byte 11 (a
/// payload byte) happens to equal the CRC of the first 11 bytes. Only the exact-length rule
/// catches it.
#[test]
fn a_flipped_length_bit_is_caught_even_when_the_shifted_checksum_matches() {
    let counts = [2070220678, -1048576728, 2002219190];
    let mut f = encode_request(67, Register::Targets as u8, 96, &encode_i32x3(counts)).unwrap();
    f.as_mut_bytes()[2] ^= 1 << 2;
    let bytes = f.as_bytes();
    assert_eq!(bytes[2], 8);
    assert_eq!(
        decode_request(67 << 1, &bytes[..12]).map(|r| r.payload.len()),
        Ok(8),
        "the first 12 bytes are a valid frame by chance"
    );
    assert_eq!(
        decode_request(67 << 1, bytes),
        Err(FrameError::Overlong { need: 12, got: 16 })
    );
}

proptest! {
    #[test]
    fn requests_round_trip(addr in 0x08u8..=0x77, reg: u8, seq: u8, payload in proptest::collection::vec(any::<u8>(), 0..=12)) {
        let f = encode_request(addr, reg, seq, &payload).unwrap();
        let r = decode_request(addr << 1, f.as_bytes()).unwrap();
        prop_assert_eq!(r.register, reg);
        prop_assert_eq!(r.seq, seq);
        prop_assert_eq!(r.payload, &payload[..]);
    }

    /// CRC-8 with polynomial 0x07 detects every single-bit error (the polynomial has more
    /// than one term), and every burst of up to 8 bits; a flip in the length byte is caught
    /// by the exact-length rule.
    #[test]
    fn any_single_bit_flip_is_detected(addr in 0x08u8..=0x77, seq: u8, counts: [i32; 3], bit in 0usize..(16 * 8)) {
        let mut f = encode_request(addr, Register::Targets as u8, seq, &encode_i32x3(counts)).unwrap();
        let bytes = f.as_mut_bytes();
        let bit = bit % (bytes.len() * 8);
        bytes[bit / 8] ^= 1 << (bit % 8);
        prop_assert!(decode_request(addr << 1, f.as_bytes()).is_err());
    }

    #[test]
    fn frames_for_another_module_are_rejected(a in 0x08u8..=0x77, b in 0x08u8..=0x77, seq: u8) {
        prop_assume!(a != b);
        let f = encode_request(a, Register::Stop as u8, seq, &[]).unwrap();
        // A single address difference is a burst within one byte: always detected.
        prop_assert!(decode_request(b << 1, f.as_bytes()).is_err());
    }

    #[test]
    fn i32_triples_round_trip(v: [i32; 3]) {
        prop_assert_eq!(decode_i32x3(&encode_i32x3(v)), v);
    }
}
