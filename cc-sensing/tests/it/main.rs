//! Integration tests of cc-sensing.

mod magnet;
