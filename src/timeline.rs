//! Per-part frame timelines (SPEC §3): which expression each face part shows at each frame.
//!
//! Time is counted in steps. Phase k (process k) lasts `T_k = max_p L_k(p)` steps with
//! `L_k(p) = r(P1-s) + r(P1-m) + return·(r(P2-s) + r(P2-m))`, `r(x) = round(x·F)`, halves up.
//! The animation has `1 + T₁ + T₂` frames; frame n shows the state n steps in (frame 0 is the
//! neutral face). Within a phase a part's state is a piecewise function of time — hold the
//! start state, move to the target, optionally hold and move back to neutral — sampled at
//! whole steps. A move of 0 steps is a jump that takes effect at the step where it stands
//! (the end of the preceding hold). Process 2 starts for all parts together at step T₁, each
//! part from where process 1 left it (its target, or neutral if it returned).

use crate::genome::{Decoded, Part, PartTiming};

/// How a move is eased between its two end states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Easing {
    /// `t²(3 − 2t)`: starts and ends at rest (the default).
    #[default]
    Smoothstep,
    Linear,
}

impl Easing {
    /// Eased fraction for linear progress `t` in [0, 1].
    pub fn apply(self, t: f64) -> f64 {
        match self {
            Easing::Smoothstep => t * t * (3.0 - 2.0 * t),
            Easing::Linear => t,
        }
    }

    /// The name the CLI takes and the manifest records.
    pub fn name(self) -> &'static str {
        match self {
            Easing::Smoothstep => "smoothstep",
            Easing::Linear => "linear",
        }
    }
}

impl std::str::FromStr for Easing {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        [Easing::Smoothstep, Easing::Linear]
            .into_iter()
            .find(|e| e.name() == s)
            .ok_or_else(|| format!("bad easing {s:?}: expected smoothstep or linear"))
    }
}

/// How an animation is timed: the frame cap F of SPEC §3, the easing of moves and the playback
/// rate. One value travels from the command line (or a session's settings) to the timeline, the
/// manifest and the encoder, so the hash and the pixels cannot disagree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AnimationSettings {
    /// Frames per process F: a timing gene x lasts `round(x·F)` steps.
    pub frame_cap: u32,
    pub easing: Easing,
    /// Frames per second of the written animation.
    pub fps: u32,
}

impl AnimationSettings {
    /// The default settings with this frame cap and easing (fps does not change the frames).
    pub fn timing(frame_cap: u32, easing: Easing) -> Self {
        AnimationSettings {
            frame_cap,
            easing,
            ..Self::default()
        }
    }

    /// The frame caps accepted (F = 1000 already makes animations of up to 4001 frames).
    pub const FRAME_CAP: std::ops::RangeInclusive<u32> = 1..=1000;
    /// Frames per second for PNG/EXR sequences and streams.
    pub const FPS: std::ops::RangeInclusive<u32> = 1..=240;
    /// Frames per second when a GIF is written: its delays are whole hundredths of a second,
    /// and players treat less than two as slow, so at most 50.
    pub const GIF_FPS: std::ops::RangeInclusive<u32> = 1..=50;

    /// Checks both ranges (the GIF range when `gif`), naming the field and the range expected.
    pub fn validate(&self, gif: bool) -> Result<(), AnimationSettingsError> {
        if !Self::FRAME_CAP.contains(&self.frame_cap) {
            return Err(AnimationSettingsError::FrameCap(self.frame_cap));
        }
        let fps = if gif { Self::GIF_FPS } else { Self::FPS };
        if !fps.contains(&self.fps) {
            return Err(AnimationSettingsError::Fps {
                fps: self.fps,
                max: *fps.end(),
                gif,
            });
        }
        Ok(())
    }
}

impl Default for AnimationSettings {
    /// F = 10, smoothstep, 20 frames per second.
    fn default() -> Self {
        AnimationSettings {
            frame_cap: 10,
            easing: Easing::Smoothstep,
            fps: 20,
        }
    }
}

/// An [`AnimationSettings`] value out of range.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AnimationSettingsError {
    #[error("frame cap {0}: expected 1..=1000")]
    FrameCap(u32),
    #[error("{fps} frames per second: expected 1..={max}{}", if *gif { " (GIFs play at most 50 frames per second; PNG/EXR and streams allow up to 240)" } else { "" })]
    Fps { fps: u32, max: u32, gif: bool },
}

/// A pure expression state a part can be in or between.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expr {
    /// Expression 0, the rest face.
    Neutral,
    /// The target of process 1 (segment C1).
    Target1,
    /// The target of process 2 (segment C3).
    Target2,
}

/// What a part is doing during the step that leads into a frame (paper's segment names).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentKind {
    /// Frame 0: before any step.
    Start,
    /// P1-s: holding the state the process started from.
    Hold,
    /// P1-m: moving to the process's target.
    Move,
    /// P2-s: holding the target before returning.
    HoldTarget,
    /// P2-m: moving back to neutral.
    Return,
    /// Finished this process early; holding while slower parts finish.
    Idle,
}

/// A part's state at one frame: the blend `lerp(from, to, t)` (t already eased), and the
/// segment it is in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartState {
    pub from: Expr,
    pub to: Expr,
    pub t: f64,
    /// 1 or 2 (0 at frame 0).
    pub process: u8,
    pub segment: SegmentKind,
}

impl PartState {
    fn pure(e: Expr, process: u8, segment: SegmentKind) -> Self {
        PartState {
            from: e,
            to: e,
            t: 0.0,
            process,
            segment,
        }
    }
}

/// Segment lengths of one part in one process, in steps (after rounding).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct SegmentLengths {
    /// r(P1-s)
    pub hold: u32,
    /// r(P1-m)
    pub moving: u32,
    /// r(P2-s); counted only when `returns`.
    pub hold_target: u32,
    /// r(P2-m); counted only when `returns`.
    pub returning: u32,
    pub returns: bool,
}

impl SegmentLengths {
    /// `r(x) = round(x·F)` with halves rounded up, as SPEC §3.
    fn from_timing(t: &PartTiming, frame_cap: u32) -> Self {
        let r = |x: f64| (x * f64::from(frame_cap)).round() as u32;
        SegmentLengths {
            hold: r(t.p1_hold),
            moving: r(t.p1_move),
            hold_target: r(t.p2_hold),
            returning: r(t.p2_move),
            returns: t.returns,
        }
    }

    /// L_k(p): the steps this part needs for the process.
    pub fn total(&self) -> u32 {
        self.hold + self.moving + u32::from(self.returns) * (self.hold_target + self.returning)
    }
}

/// The timeline of one chromosome: per part and process, its segment lengths.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    /// `lengths[k][p]` for process k+1 and part p (in [`Part::ALL`] order).
    lengths: [[SegmentLengths; 6]; 2],
    phases: [u32; 2],
    easing: Easing,
}

impl Timeline {
    /// The timeline of `decoded` with `settings`' frame cap (F ≥ 1, frames per process) and
    /// easing (its fps does not change the frames).
    pub fn new(decoded: &Decoded, settings: &AnimationSettings) -> Self {
        let (frame_cap, easing) = (settings.frame_cap, settings.easing);
        let mut lengths = [[SegmentLengths::default(); 6]; 2];
        for (k, timing) in decoded.timings.iter().enumerate() {
            for (p, t) in timing.parts.iter().enumerate() {
                lengths[k][p] = SegmentLengths::from_timing(t, frame_cap);
            }
        }
        let phase = |k: usize| {
            lengths[k]
                .iter()
                .map(SegmentLengths::total)
                .max()
                .unwrap_or(0)
        };
        Timeline {
            phases: [phase(0), phase(1)],
            lengths,
            easing,
        }
    }

    /// Total frames: `1 + T₁ + T₂` (always at least 1).
    pub fn frame_count(&self) -> u32 {
        1 + self.phases[0] + self.phases[1]
    }

    /// `[T₁, T₂]`: the steps of each phase.
    pub fn phase_lengths(&self) -> [u32; 2] {
        self.phases
    }

    /// Segment lengths of `part` in process `process` (1 or 2).
    pub fn lengths(&self, process: u8, part: Part) -> SegmentLengths {
        self.lengths[usize::from(process - 1)][part.index()]
    }

    /// The state of every part at `frame` (clamped to the last frame), in [`Part::ALL`] order.
    pub fn weights(&self, frame: u32) -> [PartState; 6] {
        let frame = frame.min(self.frame_count() - 1);
        std::array::from_fn(|p| self.part_state(p, frame))
    }

    fn part_state(&self, p: usize, frame: u32) -> PartState {
        if frame == 0 {
            return PartState::pure(Expr::Neutral, 0, SegmentKind::Start);
        }
        let first = self.lengths[0][p];
        if frame <= self.phases[0] {
            return self.within(first, Expr::Neutral, Expr::Target1, 1, frame);
        }
        let start = if first.returns {
            Expr::Neutral
        } else {
            Expr::Target1
        };
        self.within(
            self.lengths[1][p],
            start,
            Expr::Target2,
            2,
            frame - self.phases[0],
        )
    }

    /// State `j ≥ 1` steps into a process that starts at `start` and targets `target`.
    fn within(&self, l: SegmentLengths, start: Expr, target: Expr, k: u8, j: u32) -> PartState {
        let b1 = l.hold;
        let b2 = b1 + l.moving;
        let b3 = b2 + l.hold_target;
        let b4 = b3 + l.returning;
        let ease = |from: u32, len: u32| self.easing.apply(f64::from(j - from) / f64::from(len));
        // State at time j; zero-length moves are right-continuous jumps.
        let (from, to, t) = if l.returns && j >= b4 {
            (Expr::Neutral, Expr::Neutral, 0.0)
        } else if l.returns && j > b3 {
            (target, Expr::Neutral, ease(b3, l.returning))
        } else if j >= b2 {
            (target, target, 0.0)
        } else if j > b1 {
            (start, target, ease(b1, l.moving))
        } else {
            (start, start, 0.0)
        };
        // Segment of the step (j − 1, j]: the one containing time j − ½.
        let segment = if j <= b1 {
            SegmentKind::Hold
        } else if j <= b2 {
            SegmentKind::Move
        } else if l.returns && j <= b3 {
            SegmentKind::HoldTarget
        } else if l.returns && j <= b4 {
            SegmentKind::Return
        } else {
            SegmentKind::Idle
        };
        PartState {
            from,
            to,
            t,
            process: k,
            segment,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn animation_settings_ranges() {
        let ok = AnimationSettings::default();
        assert_eq!(ok.validate(true), Ok(()));
        let fast = AnimationSettings { fps: 60, ..ok };
        assert_eq!(fast.validate(false), Ok(()));
        assert!(matches!(
            fast.validate(true),
            Err(AnimationSettingsError::Fps { max: 50, .. })
        ));
        for frame_cap in [0, 1001] {
            let e = AnimationSettings { frame_cap, ..ok }.validate(false);
            assert_eq!(e, Err(AnimationSettingsError::FrameCap(frame_cap)));
        }
        assert!(AnimationSettings { fps: 0, ..ok }.validate(false).is_err());
    }

    #[test]
    fn easing_names_parse_back() {
        for e in [Easing::Smoothstep, Easing::Linear] {
            assert_eq!(e.name().parse::<Easing>(), Ok(e));
        }
        assert!("cubic"
            .parse::<Easing>()
            .unwrap_err()
            .contains("smoothstep or linear"));
    }
    use crate::genome::{Chromosome, PROCESS_OFFSET};
    use SegmentKind::*;

    /// Sets part `p`'s timing genes of process `k` (1 or 2).
    fn set_timing(c: &mut Chromosome, k: usize, p: Part, v: [f64; 5]) {
        let base = 38 + (k - 1) * PROCESS_OFFSET + 5 * p.index();
        for (i, x) in v.iter().enumerate() {
            c.set(base + i, *x).unwrap();
        }
    }

    fn timeline(c: &Chromosome, f: u32) -> Timeline {
        Timeline::new(&c.decode(), &AnimationSettings::timing(f, Easing::Linear))
    }

    #[test]
    fn all_zero_timing_is_one_neutral_frame() {
        let t = timeline(&Chromosome::neutral(), 10);
        assert_eq!(t.frame_count(), 1);
        for s in t.weights(0) {
            assert_eq!(
                (s.from, s.to, s.segment),
                (Expr::Neutral, Expr::Neutral, Start)
            );
        }
    }

    #[test]
    fn return_flag_adds_the_second_half() {
        let mut c = Chromosome::neutral();
        set_timing(&mut c, 1, Part::Mouth, [0.2, 0.3, 0.4, 0.5, 0.0]);
        assert_eq!(timeline(&c, 10).frame_count(), 1 + 2 + 3);
        set_timing(&mut c, 1, Part::Mouth, [0.2, 0.3, 0.4, 0.5, 1.0]);
        let t = timeline(&c, 10);
        assert_eq!(t.frame_count(), 1 + 2 + 3 + 4 + 5);
        let segs: Vec<SegmentKind> = (0..t.frame_count())
            .map(|f| t.weights(f)[Part::Mouth.index()].segment)
            .collect();
        let expect = [Start, Hold, Hold, Move, Move, Move]
            .into_iter()
            .chain([HoldTarget; 4])
            .chain([Return; 5]);
        assert_eq!(segs, expect.collect::<Vec<_>>());
        let m = |f| t.weights(f)[Part::Mouth.index()];
        assert_eq!((m(2).from, m(2).to), (Expr::Neutral, Expr::Neutral));
        assert_eq!(
            (m(4).from, m(4).to, m(4).t),
            (Expr::Neutral, Expr::Target1, 2.0 / 3.0)
        );
        assert_eq!(m(5).to, Expr::Target1);
        assert_eq!(
            (m(12).from, m(12).to, m(12).t),
            (Expr::Target1, Expr::Neutral, 0.6)
        );
        assert_eq!((m(14).from, m(14).to), (Expr::Neutral, Expr::Neutral));
    }

    #[test]
    fn one_slow_part_holds_the_others_and_phase_two_starts_together() {
        let mut c = Chromosome::neutral();
        set_timing(&mut c, 1, Part::BrowL, [0.0, 0.2, 0.0, 0.0, 0.0]);
        set_timing(&mut c, 1, Part::Head, [0.5, 0.5, 0.0, 0.0, 0.0]);
        set_timing(&mut c, 2, Part::BrowL, [0.0, 0.1, 0.0, 0.0, 0.0]);
        let t = timeline(&c, 10);
        assert_eq!(t.phase_lengths(), [10, 1]);
        assert_eq!(t.frame_count(), 12);
        let brow = |f| t.weights(f)[Part::BrowL.index()];
        assert_eq!((brow(2).from, brow(2).to), (Expr::Target1, Expr::Target1));
        assert_eq!(brow(5).segment, Idle);
        assert_eq!(brow(10).to, Expr::Target1);
        // Phase 2 starts from Expression 1 (no return) at frame 11.
        assert_eq!(
            (brow(11).from, brow(11).to, brow(11).process),
            (Expr::Target2, Expr::Target2, 2)
        );
        let head = |f| t.weights(f)[Part::Head.index()];
        // All-zero timing: a 0-step hold then a 0-step move, i.e. an immediate jump.
        assert_eq!((head(11).from, head(11).segment), (Expr::Target2, Idle));
    }

    #[test]
    fn zero_length_move_jumps_at_the_end_of_its_hold() {
        let mut c = Chromosome::neutral();
        set_timing(&mut c, 1, Part::EyeL, [0.3, 0.0, 0.0, 0.0, 0.0]);
        let t = timeline(&c, 10);
        assert_eq!(t.frame_count(), 4);
        let e = |f| t.weights(f)[Part::EyeL.index()];
        assert_eq!(e(2).to, Expr::Neutral);
        assert_eq!((e(3).from, e(3).segment), (Expr::Target1, Hold));
    }

    #[test]
    fn frame_cap_one_rounds_halves_up() {
        let mut c = Chromosome::neutral();
        set_timing(&mut c, 1, Part::Mouth, [0.5, 0.49, 0.0, 0.0, 0.0]);
        set_timing(&mut c, 2, Part::Mouth, [1.0, 1.0, 0.5, 0.5, 1.0]);
        let t = timeline(&c, 1);
        assert_eq!(t.lengths(1, Part::Mouth).total(), 1);
        assert_eq!(t.lengths(2, Part::Mouth).total(), 4);
        assert_eq!(t.frame_count(), 1 + 1 + 4);
    }

    #[test]
    fn smoothstep_eases_moves() {
        let mut c = Chromosome::neutral();
        set_timing(&mut c, 1, Part::Mouth, [0.0, 0.4, 0.0, 0.0, 0.0]);
        let t = Timeline::new(
            &c.decode(),
            &AnimationSettings::timing(10, Easing::Smoothstep),
        );
        let ts: Vec<f64> = (1..=4)
            .map(|f| t.weights(f)[Part::Mouth.index()].t)
            .collect();
        assert_eq!(ts[0], 0.15625);
        assert_eq!(ts[1], 0.5);
        assert_eq!(ts[3], 0.0); // reached: a pure Target1 state
        assert_eq!(t.weights(4)[Part::Mouth.index()].from, Expr::Target1);
    }
}
