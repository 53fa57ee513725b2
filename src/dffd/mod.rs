//! Two-level Dirichlet free-form deformation (SPEC §4, eq 1): p′ = p + Σⱼ xⱼ(p) Δpⱼ, where xⱼ
//! are the Sibson coordinates of p among the control points and Δpⱼ their displacements.
//!
//! Coordinates depend only on rest positions, so [`TwoLevelDffd::new`] computes them once per
//! rig. Level 1 moves the level-2 control set P² from the 10 key points (and the fixed anchors);
//! level 2 moves every vertex with a mask > 0 from P² (and the anchors). Both levels are linear,
//! so they compose into one table of 10 weights per moving vertex: the per-frame cost is
//! 10 multiply-adds per moving vertex, whatever the rig's control density.

mod sibson;
mod two_level;

pub use sibson::{ControlLabel, ControlSet, SibsonError, SparseCoordinates};
pub use two_level::{DffdError, DffdRegion, DffdSetup, RegionDffd, TwoLevelDffd};
