//! Integration tests of cc-hw: protocol, driver (embedded-hal-mock), simulator, supervisor,
//! controllers and the scalability calculator.

mod arm;
mod asynch;
mod control;
mod driver;
mod protocol;
mod scalability;
mod sim;

use cc_hw::{ModuleHardware, SimBus, SimSettings};
use cc_kinematics::Section;

/// Bitwise CRC-8 (poly 0x07, init 0): an implementation independent of the `crc` crate.
pub(crate) fn crc8_bitwise(bytes: &[u8]) -> u8 {
    let mut c = 0u8;
    for &b in bytes {
        c ^= b;
        for _ in 0..8 {
            c = if c & 0x80 != 0 {
                (c << 1) ^ 0x07
            } else {
                c << 1
            };
        }
    }
    c
}

/// One gen-1 module at 0x10 on a simulated bus.
pub(crate) fn one_module_bus(settings: &SimSettings) -> SimBus {
    SimBus::chain(
        &[Section::origami_gen1()],
        &ModuleHardware::origami_gen1(),
        settings,
    )
    .unwrap()
}
