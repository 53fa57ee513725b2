//! The default head: a generated, rigged human head that facevo ships.
//!
//! The paper deforms FaceGen's proprietary standard head; facevo generates its own so that it is
//! ours, reproducible and changeable. [`build`] models the skin as a signed-distance function
//! ([`model`]), meshes and decimates it ([`mesher`]), paints it ([`paint`]), adds eyeballs and a
//! mouth cavity ([`parts`]) and rigs it ([`rigging`]); [`obj`] writes the committed
//! `assets/head.obj` and `assets/head.rig.json`; [`template`] carries the rig's rules onto a
//! user's mesh (`facevo rig template`). Everything is deterministic: the same code gives
//! the same bytes, which a test checks against the committed files.

pub mod mesher;
pub mod model;
pub mod obj;
pub mod paint;
pub mod parts;
pub mod rigging;
pub mod sdf;
pub mod template;

use glam::Vec3;
use mesher::TriMesh;

/// Grid spacing of the skin's isosurface in millimetres (a pixel at 256×256 is about 1 mm).
pub const GRID_MM: f32 = 1.0;
/// Triangle budget of the decimated skin.
pub const SKIN_TRIANGLES: usize = 22_700;

/// File names of the default head's assets.
pub const OBJ_NAME: &str = "head.obj";
pub const RIG_NAME: &str = "head.rig.json";

/// The generated asset files' contents.
pub struct HeadAssets {
    /// `head.obj`.
    pub obj: String,
    /// `head.rig.json`, naming `head.obj` beside it.
    pub rig_json: String,
}

/// Generates the default head's OBJ and rig (what `facevo asset build-head` writes).
pub fn build() -> HeadAssets {
    let parts = build_parts();
    let rig = rigging::rig_file(&parts, OBJ_NAME);
    HeadAssets {
        obj: obj::write_obj(&parts),
        rig_json: crate::rig::file::to_json(&rig),
    }
}

/// One named part of the generated head, with sRGB vertex colours.
pub struct Part {
    pub name: &'static str,
    pub mesh: TriMesh,
    pub colors: Vec<[f32; 3]>,
}

/// The generated parts in file order: `skin`, `eye_l`, `eye_r`, `mouth_cavity`, `teeth_upper`,
/// `teeth_lower`, `tongue`.
pub fn build_parts() -> Vec<Part> {
    let skin = build_skin();
    let colors = skin
        .positions
        .iter()
        .map(|&p| paint::skin_color(p))
        .collect();
    let mut parts = vec![Part {
        name: "skin",
        mesh: skin,
        colors,
    }];
    let right = model::EYE_CENTER * Vec3::new(-1.0, 1.0, 1.0);
    for (name, centre) in [("eye_l", model::EYE_CENTER), ("eye_r", right)] {
        let eye = parts::eyeball(centre);
        parts.push(Part {
            name,
            mesh: eye.mesh,
            colors: eye.colors,
        });
    }
    let mouth = [
        ("mouth_cavity", parts::mouth_cavity()),
        ("teeth_upper", parts::teeth_upper()),
        ("teeth_lower", parts::teeth_lower()),
        ("tongue", parts::tongue()),
    ];
    for (name, part) in mouth {
        parts.push(Part {
            name,
            mesh: part.mesh,
            colors: part.colors,
        });
    }
    for part in &parts {
        // The OBJ's `v` order must be the order faces first use vertices (tobj's numbering).
        debug_assert_eq!(
            mesher::compact(&part.mesh.positions, &part.mesh.indices).positions,
            part.mesh.positions,
            "{}: vertices must be in first-use order",
            part.name
        );
    }
    parts
}

/// The skin: isosurface, cleaned, projected and decimated, denser where colour or shape change.
fn build_skin() -> TriMesh {
    let sdf = |p: Vec3| model::skin(p);
    let raw = mesher::mesh_sdf(&sdf, model::BOUNDS_MIN, model::BOUNDS_MAX, GRID_MM);
    let mut skin = mesher::largest_component(&mesher::drop_non_manifold(&raw));
    mesher::project_to_surface(&mut skin, &sdf, 1, 0.4 * GRID_MM);
    // Attributes steer the decimator: colour edges (brows, lips, lash lines) and a detail weight
    // on the moving regions keep their vertices.
    let mut attributes = Vec::with_capacity(skin.positions.len() * 4);
    for &p in &skin.positions {
        let c = paint::skin_color(p);
        attributes.extend([c[0], c[1], c[2], detail_weight(p)]);
    }
    let skin = mesher::decimate(&skin, &attributes, &[1.0, 1.0, 1.0, 1.0], SKIN_TRIANGLES);
    let skin = mesher::largest_component(&mesher::drop_non_manifold(&skin));
    let mut skin = mesher::fill_holes(&skin);
    mesher::project_to_surface(&mut skin, &sdf, 3, 0.4 * GRID_MM);
    skin
}

/// 1 around brows, lids and lips (which deform), 0 elsewhere.
fn detail_weight(p: Vec3) -> f32 {
    let q = Vec3::new(p.x.abs(), p.y, p.z);
    if q.z < 50.0 {
        return 0.0;
    }
    let eye = (q - model::EYE_CENTER).length() < 24.0;
    // The lips, not the hidden walls of the cavity behind them.
    let mouth = q.x < 32.0
        && (q.y - model::MOUTH_SLIT_Y).abs() < 14.0
        && sdf::ellipsoid(q, model::MOUTH_CAVITY_CENTER, model::MOUTH_CAVITY_RADII) > 2.0;
    let brow = q.x < 56.0 && q.y > 12.0 && q.y < 34.0;
    if eye || mouth || brow {
        1.0
    } else {
        0.0
    }
}
