//! facevo: evolve and render 3D facial expression animations.
//!
//! The pipeline follows the paper (SPEC.md): decode a 134-gene chromosome ([`genome`]) →
//! per-part frame timelines ([`timeline`]) → two-level DFFD per frame ([`dffd`], driven by a
//! [`rig`]) → eye and head rotation ([`pose`]) → offscreen wgpu render ([`render`]) → encode
//! ([`encode`]). [`animation`] joins posing and rendering for one chromosome at a time;
//! [`batch`] composes the stages over population files; [`iga`] evolves them and
//! [`session`] lets people drive the evolution. [`head`] generates the default head.

pub mod animation;
pub mod batch;
pub mod dffd;
pub mod encode;
pub mod frame;
pub mod fsutil;
pub mod genome;
pub mod head;
pub mod iga;
pub mod mesh;
pub mod population;
pub mod pose;
pub mod render;
pub mod rig;
pub mod rng;
pub mod serve;
pub mod session;
pub mod study;
pub mod timeline;
