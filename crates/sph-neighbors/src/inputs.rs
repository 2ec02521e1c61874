//! The checks of a search's inputs that every strategy shares.

use crate::{Domain, NeighborError};
use glam::DVec2;

/// Checks the inputs every strategy shares: radius, finiteness, wrapping and
/// period length.
pub(crate) fn validate(
    positions: &[DVec2],
    radius: f64,
    domain: &Domain,
) -> Result<(), NeighborError> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(NeighborError::BadRadius(radius));
    }
    let len = domain.lengths();
    for axis in 0..2 {
        if domain.periodic[axis] && len[axis] < 2.0 * radius {
            return Err(NeighborError::PeriodTooShort {
                axis,
                length: len[axis],
                radius,
            });
        }
    }
    for (index, p) in positions.iter().enumerate() {
        if !p.is_finite() {
            return Err(NeighborError::NonFinite {
                index,
                x: p.x,
                y: p.y,
            });
        }
        for axis in 0..2 {
            if domain.periodic[axis] && (p[axis] < domain.min[axis] || p[axis] > domain.max[axis]) {
                return Err(NeighborError::NotWrapped {
                    index,
                    x: p.x,
                    y: p.y,
                });
            }
        }
    }
    Ok(())
}
