//! (moved here by issue 11; see [`crate::reproduce`])
