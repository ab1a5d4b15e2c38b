//! Track: rail irregularities over distance (from files or synthesised from published spectra)
//! and the rail offsets they impose at the wheel–rail contact (DESIGN.md §5, "Track").

pub mod cli;
pub mod elastic;
pub mod element;
pub mod irregularity;
pub mod receptance;

use crate::geometry::RailPose;

/// Rigid offsets of the left and right rail cross-sections as a function of the distance along
/// the track — what the contact search needs from a track with irregularities.
pub trait RailOffsets: Send + Sync {
    /// Offsets `[left, right]` at track distance `s` [m] (lateral `dy` to the left [m], vertical
    /// `dz` up [m], roll [rad]).
    fn at(&self, s: f64) -> [RailPose; 2];
}
