//! Integration tests of cc-sensing.

mod calibrate;
mod magnet;
