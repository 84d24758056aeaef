//! Range checks shared by the swarm's configuration types.

use crate::error::{Error, Result};

/// `v` is finite and `>= 0`, else [`Error::InvalidConfig`] naming `field`.
pub(crate) fn nonneg(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidConfig(format!(
            "{field} must be finite and >= 0, got {v}"
        )))
    }
}

/// `v` is finite and `> 0`, else [`Error::InvalidConfig`] naming `field`.
pub(crate) fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidConfig(format!(
            "{field} must be finite and > 0, got {v}"
        )))
    }
}
