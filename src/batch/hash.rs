//! Content hashes that decide whether an output is up to date (resume) — equal hash ⇒ the
//! same bytes would be written.

use super::RenderSettingsRecord;
use crate::genome::Chromosome;
use sha2::{Digest, Sha256};

/// Bumped when a change to facevo would change output bytes for the same inputs (2: back faces
/// of closed parts culled; 3: level of detail by output size); a change confined to renders
/// over a translucent background bumps [`TRANSLUCENT_BACKGROUND_REVISION`] instead.
pub const OUTPUT_REVISION: u32 = 3;

/// Bumped when a change would change only renders over a background with alpha below 255 (1:
/// outline pixels hold the head's colour, the background's taken out). Hashed only into those
/// renders, so that no other output is re-rendered for it.
pub const TRANSLUCENT_BACKGROUND_REVISION: u32 = 1;

/// Whether `settings` render over a background with alpha below 255.
fn translucent(settings: &RenderSettingsRecord) -> bool {
    crate::frame::parse_rgba_hex(&settings.background).is_ok_and(|c| c[3] < 255)
}

/// SHA-256 (hex) of one individual's render: chromosome, settings (including the rig hash and
/// adapter) and facevo's output revision ([`TRANSLUCENT_BACKGROUND_REVISION`] too where it
/// applies).
pub fn render_hash(chromosome: &Chromosome, settings: &RenderSettingsRecord) -> String {
    let mut h = Sha256::new();
    h.update(b"facevo-render\0");
    h.update(OUTPUT_REVISION.to_le_bytes());
    if translucent(settings) {
        h.update(b"translucent-background\0");
        h.update(TRANSLUCENT_BACKGROUND_REVISION.to_le_bytes());
    }
    for g in chromosome.genes() {
        h.update(g.to_le_bytes());
    }
    h.update(serde_json::to_vec(settings).expect("settings serialise"));
    crate::fsutil::to_hex(&h.finalize())
}

/// SHA-256 (hex) of a sequence of byte strings (e.g. a rig file and its OBJ), length-prefixed
/// so that moving bytes between parts changes the hash.
pub fn bytes_hash<'a>(parts: impl IntoIterator<Item = &'a [u8]>) -> String {
    let mut h = Sha256::new();
    for p in parts {
        h.update((p.len() as u64).to_le_bytes());
        h.update(p);
    }
    crate::fsutil::to_hex(&h.finalize())
}

/// SHA-256 (hex) of everything a rig holds (mesh, limits, weights, camera): what the
/// manifest records as `rig_hash`.
pub fn rig_hash(rig: &crate::rig::Rig) -> String {
    bytes_hash([format!("{rig:?}").as_bytes()])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_input_change_changes_the_hash() {
        let s = super::super::manifest::tests::settings();
        let c = Chromosome::neutral();
        let base = render_hash(&c, &s);
        assert_eq!(base.len(), 64);
        assert_eq!(base, render_hash(&c, &s));
        let mut c2 = c.clone();
        c2.set(1, 0.5).unwrap();
        assert_ne!(base, render_hash(&c2, &s));
        let mut s2 = s.clone();
        s2.fps = 25;
        assert_ne!(base, render_hash(&c, &s2));
        assert_ne!(
            bytes_hash([&b"ab"[..], b"c"]),
            bytes_hash([&b"a"[..], b"bc"])
        );
    }

    /// The hash as it was before [`TRANSLUCENT_BACKGROUND_REVISION`].
    fn hash_without_revision(c: &Chromosome, s: &RenderSettingsRecord) -> String {
        let mut h = Sha256::new();
        h.update(b"facevo-render\0");
        h.update(OUTPUT_REVISION.to_le_bytes());
        for g in c.genes() {
            h.update(g.to_le_bytes());
        }
        h.update(serde_json::to_vec(s).expect("settings serialise"));
        crate::fsutil::to_hex(&h.finalize())
    }

    #[test]
    fn only_renders_over_a_translucent_background_are_re_rendered_for_its_revision() {
        let c = Chromosome::neutral();
        let mut s = super::super::manifest::tests::settings();
        for (formats, background, changed) in [
            (vec!["gif", "png", "exr"], "#e8eaee", false),
            (vec!["exr"], "#e8eaee", false),
            (vec!["gif", "png", "webp"], "#e8eaee80", true),
            (vec!["exr"], "#00000000", true),
            (vec!["png", "exr"], "#e8eaee80", true),
        ] {
            s.formats = formats.iter().map(|f| f.to_string()).collect();
            s.background = background.into();
            assert_eq!(
                render_hash(&c, &s) != hash_without_revision(&c, &s),
                changed,
                "{formats:?} over {background}"
            );
        }
    }
}
