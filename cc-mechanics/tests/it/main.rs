//! Integration tests of cc-mechanics: one binary, one module per concern.

mod sorosim;
