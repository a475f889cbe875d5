//! (filled by issue 11's move of the kinematics experiments; see [`crate::reproduce`])

use crate::reproduce::{Options, Result, Section};

/// Every study of this area, in the order of `RESULTS.md`.
///
/// # Errors
/// A study failed or a claim it checks did not hold.
pub fn sections(_opts: &Options) -> Result<Vec<Section>> {
    Ok(Vec::new())
}
