//! Chromosome + frame → pose targets → posed mesh, over a whole animation (SPEC §3–5).

use super::poser::Poser;
use super::targets::PoseTargets;
use crate::genome::{Decoded, Part};
use crate::mesh::Mesh;
use crate::timeline::{AnimationSettings, Expr, PartState, Timeline};

/// One frame's targets from the timeline's per-part states: each part shows
/// `lerp(value(from), value(to), t)` of its own genes, where value(Neutral) is all zero and
/// value(Target k) is expression k with the symmetry decisions applied.
pub fn frame_targets(expressions: &[PoseTargets; 2], states: &[PartState; 6]) -> PoseTargets {
    let value = |e: Expr| match e {
        Expr::Neutral => PoseTargets::neutral(),
        Expr::Target1 => expressions[0],
        Expr::Target2 => expressions[1],
    };
    let mut out = PoseTargets::neutral();
    for (part, s) in Part::ALL.into_iter().zip(states) {
        out.set_part(part, &PoseTargets::lerp(&value(s.from), &value(s.to), s.t));
    }
    out
}

/// An individual's animation on one rig: a timeline and the two decoded targets. Posing frame
/// n costs one [`Poser::pose_into`]; nothing depends on how the rig was built.
pub struct Animation<'a> {
    poser: &'a Poser,
    timeline: Timeline,
    expressions: [PoseTargets; 2],
}

impl<'a> Animation<'a> {
    /// The animation of `decoded` timed by `settings` (frame cap and easing, SPEC §3).
    pub fn new(poser: &'a Poser, decoded: &Decoded, settings: &AnimationSettings) -> Self {
        Animation {
            poser,
            timeline: Timeline::new(decoded, settings),
            expressions: decoded
                .expressions
                .each_ref()
                .map(PoseTargets::of_expression),
        }
    }

    /// Number of frames, `1 + T₁ + T₂`.
    pub fn frame_count(&self) -> u32 {
        self.timeline.frame_count()
    }

    /// The poser this animation poses with (and through it the rig).
    pub fn poser(&self) -> &'a Poser {
        self.poser
    }

    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    /// Targets shown at `frame` (clamped to the last frame).
    pub fn targets(&self, frame: u32) -> PoseTargets {
        frame_targets(&self.expressions, &self.timeline.weights(frame))
    }

    /// Poses `frame` into `mesh` (a clone of the rest mesh, reused across frames).
    pub fn pose_into(&self, frame: u32, mesh: &mut Mesh) {
        self.poser.pose_into(&self.targets(frame), mesh);
    }

    /// Every frame's posed mesh, in order.
    pub fn frames(&self) -> impl Iterator<Item = Mesh> + '_ {
        (0..self.frame_count()).map(|f| self.poser.pose(&self.targets(f)))
    }
}

impl Poser {
    /// Shorthand for [`Animation::new`].
    pub fn animate(&self, decoded: &Decoded, settings: &AnimationSettings) -> Animation<'_> {
        Animation::new(self, decoded, settings)
    }
}
