//! A starting rig for a user's mesh (`facevo rig template`): the default head's rig stretched
//! onto the new mesh's bounding box, key points snapped to its front surface.
//!
//! It is a guess for the user to correct (check it with `facevo rig check`): key points land
//! where the default head has them relative to the head's box, so a head with a long neck or
//! hair volume needs them moved. Mask and lid weights use the default head's rules in the
//! stretched space.

use super::rigging::{deformation_mask, lid_weight, region_weights, wrinkle_lines};
use crate::mesh::Mesh;
use crate::rig::check::{fmt_number, fmt_point};
use crate::rig::eyes::{find_eyeballs, group_sphere, FoundEye};
use crate::rig::file::{KeyPointFile, PointRef, RigFile};
use crate::rig::obj::ObjLines;
use crate::rig::{Problem, Rig, RigError};
use glam::Vec3;

/// Maps the default head's space onto `mesh`'s bounding box.
struct BoxMap {
    from_min: Vec3,
    from_size: Vec3,
    to_min: Vec3,
    to_size: Vec3,
}

impl BoxMap {
    fn forward(&self, p: Vec3) -> Vec3 {
        self.to_min + (p - self.from_min) / self.from_size * self.to_size
    }
    fn back(&self, p: Vec3) -> Vec3 {
        self.from_min + (p - self.to_min) / self.to_size * self.from_size
    }
    fn scale(&self) -> Vec3 {
        self.to_size / self.from_size
    }
}

/// A template rig for `mesh` naming `obj` (relative to where the rig will be written), its eyes
/// the groups `eye_l` / `eye_r` at the spheres fitted to them (where the mesh lacks them, where
/// the default head has them). `None` for an empty mesh. [`template_for`] also handles heads
/// whose eyeballs are not groups, and checks the result.
pub fn template(mesh: &Mesh, obj: &str) -> Option<RigFile> {
    let eyes = named_eyes(mesh).map_or(Eyes::DefaultGroups, Eyes::Found);
    template_with(mesh, obj, &eyes)
}

/// Where a template's eyes come from.
enum Eyes {
    /// Groups `eye_l` / `eye_r`, placed as the default head's eyes stretched onto the mesh.
    DefaultGroups,
    /// Eyeballs at these spheres: groups `eye_l` / `eye_r` fitted, or components found and
    /// moved into such groups.
    Found([FoundEye; 2]),
    /// No eyeballs: the rig has `"eyes": []`.
    None,
}

/// What `facevo rig template` writes.
#[derive(Clone, Debug)]
pub struct Template {
    pub file: RigFile,
    /// When the eyeballs were found inside another group: the OBJ to write under the rig's
    /// `mesh.obj` name, the user's mesh with the eyeballs as objects `eye_l` / `eye_r`.
    pub split_obj: Option<String>,
    /// What the user should know (how the eyes were found, or that there are none).
    pub notes: Vec<String>,
    /// What looks wrong in the rig although it passes the check ([`crate::rig::check::warnings`]).
    pub warnings: Vec<String>,
    /// With `split_obj`: for `eye_l` and `eye_r`, the triangles of the user's mesh each was
    /// cut from (so a textured head's eyeballs keep the image those triangles wore).
    pub eye_triangles: Vec<(String, Vec<u32>)>,
}

/// A template rig for `mesh` (read from `mesh_name`, where `lines` places its vertices and
/// faces for messages; named `obj` relative to the rig), checked
/// exactly as `facevo rig check` will check it. Eyes: the groups `eye_l` and `eye_r` when the
/// mesh has them; else eyeballs found as nearly spherical mirrored components, moved into their
/// own objects of a new OBJ named `split_obj` (returned in [`Template::split_obj`]); else none.
/// A mesh without faces, with non-finite or absurd coordinates, or whose template would not
/// pass the check is an error naming every problem.
pub fn template_for(
    mesh: &Mesh,
    obj: &str,
    split_obj: &str,
    mesh_name: &str,
    lines: Option<&ObjLines>,
) -> Result<Template, RigError> {
    let problems = crate::rig::obj::mesh_problems(mesh, mesh_name, lines);
    if !problems.is_empty() {
        return Err(RigError::Invalid { problems });
    }
    let mut notes = Vec::new();
    let mut eye_triangles = Vec::new();
    let (file, rig_mesh, split) = if let Some(named) = named_eyes(mesh) {
        notes.push(format!(
            "eyes: groups eye_l / eye_r, centred at {} and {}, radius {} and {} (spheres fitted \
             to each group's vertices)",
            fmt_point(named[0].center),
            fmt_point(named[1].center),
            fmt_number(named[0].radius),
            fmt_number(named[1].radius)
        ));
        facing_forward(mesh, &named, mesh_name, "the groups eye_l / eye_r")?;
        let file = template_with(mesh, obj, &Eyes::Found(named));
        (file, mesh.clone(), None)
    } else if let Some(found) = find_eyeballs(mesh) {
        facing_forward(mesh, &found, mesh_name, "the eyeballs found")?;
        let text = split_obj_text(mesh, &found, mesh_name);
        let split_mesh =
            crate::rig::obj::parse_obj(text.as_bytes()).map_err(|message| RigError::Obj {
                file: split_obj.to_string(),
                message,
            })?;
        notes.push(format!(
            "no groups eye_l / eye_r in {mesh_name}: found the eyeballs as separate parts \
             (centres {} and {}, radius {} and {}) and wrote them as objects eye_l / eye_r \
             of {split_obj}, which the rig uses",
            fmt_point(found[0].center),
            fmt_point(found[1].center),
            fmt_number(found[0].radius),
            fmt_number(found[1].radius)
        ));
        for (name, eye) in ["eye_l", "eye_r"].into_iter().zip(&found) {
            eye_triangles.push((name.to_string(), eye.triangles.clone()));
        }
        let file = template_with(&split_mesh, split_obj, &Eyes::Found(found));
        (file, split_mesh, Some(text))
    } else {
        notes.push(format!(
            "no eyeballs found in {mesh_name} (no groups eye_l / eye_r, no pair of separate \
             round parts): the rig has no eyes, so gaze and lid genes move nothing; put each \
             eyeball in its own object (`o eye_l`, `o eye_r`) and run rig template again to add them"
        ));
        (template_with(mesh, obj, &Eyes::None), mesh.clone(), None)
    };
    let file = file.ok_or_else(|| RigError::Invalid {
        problems: vec![Problem::new(
            mesh_name,
            "vertices",
            "0",
            "a mesh with vertices and faces (`v`, `f`)",
        )],
    })?;
    let obj_name = if split.is_some() {
        split_obj
    } else {
        mesh_name
    };
    let lines = if split.is_some() { None } else { lines };
    let rig = crate::rig::validate::build_rig(
        &file,
        rig_mesh,
        crate::rig::error::TEMPLATE_RIG,
        obj_name,
        lines,
    )?;
    Ok(Template {
        file,
        split_obj: split,
        notes,
        warnings: crate::rig::check::warnings(&rig),
        eye_triangles,
    })
}

/// Heads face +z: eyes behind the head's middle along z mean a head facing −z, whose rig
/// would sit on the back of the skull. Refused, saying how to turn it.
fn facing_forward(
    mesh: &Mesh,
    eyes: &[FoundEye; 2],
    mesh_name: &str,
    what: &str,
) -> Result<(), RigError> {
    let centers = [eyes[0].center, eyes[1].center];
    if let Some(middle) = crate::rig::eyes::behind_the_middle(mesh, centers) {
        return Err(RigError::Invalid {
            problems: vec![Problem::new(
                mesh_name,
                "eyes",
                format!(
                    "{what} at z = {} and {}, behind the head's middle (z = {}): the face looks \
                     down −z",
                    fmt_number(eyes[0].center.z),
                    fmt_number(eyes[1].center.z),
                    fmt_number(middle)
                ),
                "a head facing +z with +y up (README, Custom heads): turn it 180° about the y \
                 axis in your modeller (or pick exporter axes so the face looks down +z) and run \
                 rig template again",
            )],
        });
    }
    Ok(())
}

/// The spheres fitted to groups `eye_l` and `eye_r`, when the mesh has both.
fn named_eyes(mesh: &Mesh) -> Option<[FoundEye; 2]> {
    let fit = |name: &str| {
        let sphere = group_sphere(mesh, name)?;
        Some(FoundEye {
            triangles: Vec::new(),
            center: sphere.center,
            radius: sphere.radius,
        })
    };
    Some([fit("eye_l")?, fit("eye_r")?])
}

fn split_obj_text(mesh: &Mesh, found: &[FoundEye; 2], mesh_name: &str) -> String {
    crate::rig::eyes::split_obj(
        mesh,
        found,
        &format!(
            "{mesh_name} with its eyeballs as objects eye_l and eye_r (written by facevo rig template)"
        ),
    )
}

fn template_with(mesh: &Mesh, obj: &str, eyes: &Eyes) -> Option<RigFile> {
    let default = Rig::default_head();
    let (dmin, dmax) = default.mesh.skin_bounds()?;
    let (min, max) = mesh.skin_bounds()?;
    let map = BoxMap {
        from_min: dmin,
        from_size: (dmax - dmin).max(Vec3::splat(1e-6)),
        to_min: min,
        to_size: (max - min).max(Vec3::splat(1e-6)),
    };
    let mut file: RigFile =
        crate::rig::parse_file(crate::rig::DEFAULT_RIG_JSON, "head.rig.json").ok()?;
    file.mesh.obj = obj.to_string();
    file.mesh.groups = mesh.groups.iter().map(|g| g.name.clone()).collect();
    let scale = map.scale();
    let r3 = rounding(max - min);
    let pos = |p: Vec3| Some(p.to_array().map(r3));
    file.key_points = (default.key_points.iter())
        .map(|kp| KeyPointFile {
            name: kp.name.clone(),
            vertex: Some(front_vertex(mesh, map.forward(kp.position))),
            position: None,
            limits: (kp.limits * scale).to_array().map(r3),
        })
        .collect();
    separate_key_points(&mut file.key_points, &default, &map, mesh);
    file.controls = (default.controls.iter())
        .map(|&p| PointRef {
            vertex: None,
            position: pos(map.forward(p)),
        })
        .collect();
    file.anchors = (default.anchors.iter())
        .map(|&p| PointRef {
            vertex: None,
            position: pos(map.forward(p)),
        })
        .collect();
    let eye_groups: Vec<String> = match eyes {
        Eyes::None => Vec::new(),
        _ => ["eye_l", "eye_r"].map(String::from).to_vec(),
    };
    let rigid = |i: usize| {
        (mesh.groups.iter())
            .any(|g| eye_groups.contains(&g.name) && g.vertices.contains(&(i as u32)))
    };
    // Mask and fold lines by the default head's rules in the stretched space.
    let by_rule = |rule: fn(Vec3) -> f32| -> Vec<f64> {
        (mesh.positions.iter().enumerate())
            .map(|(i, &p)| if rigid(i) { 0.0 } else { r3(rule(map.back(p))) })
            .collect()
    };
    file.mask = by_rule(deformation_mask);
    file.wrinkles = by_rule(wrinkle_lines);
    // The default regions keep their members (same key points, control and anchor order);
    // their weights follow the default head's rules in the stretched space, like the mask.
    let weights: Vec<_> = (mesh.positions.iter())
        .map(|&p| region_weights(map.back(p)))
        .collect();
    for (r, region) in file.regions.iter_mut().enumerate() {
        region.weights = weights.iter().map(|w| w[r]).collect();
    }
    for (side, eye) in file.eyes.iter_mut().enumerate() {
        let d = &default.eyes[side];
        match eyes {
            Eyes::Found(found) => {
                // The lid rules of the default eye, carried onto the eye found.
                let f = &found[side];
                eye.center = pos(f.center).unwrap_or_default();
                eye.radius = r3(f.radius);
                let k = d.radius / f.radius.max(f32::MIN_POSITIVE);
                eye.lid_weights = (mesh.positions.iter())
                    .map(|&p| r3(lid_weight(d.center + (p - f.center) * k, side)))
                    .collect();
            }
            _ => {
                eye.center = pos(map.forward(d.center)).unwrap_or_default();
                eye.radius = r3(d.radius * scale.min_element());
                eye.lid_weights = mesh
                    .positions
                    .iter()
                    .map(|&p| r3(lid_weight(map.back(p), side)))
                    .collect();
            }
        }
    }
    if let Eyes::None = eyes {
        file.eyes.clear();
    }
    file.head.pivot = pos(map.forward(default.head.pivot)).unwrap_or_default();
    file.camera.target = pos(map.forward(default.camera.target)).unwrap_or_default();
    file.camera.distance = r3(default.camera.distance * scale.y);
    file.gloss
        .groups
        .retain(|name, _| mesh.group(name).is_some());
    Some(file)
}

/// Rounds a template's numbers to about six significant digits of the head's size (`size`,
/// its extent), and never to fewer than three decimals: a millimetre head keeps its
/// thousandths (the committed templates' text), a head measured in metres or smaller keeps the
/// detail that separates its key points.
fn rounding(size: Vec3) -> impl Fn(f32) -> f64 + Copy {
    let extent = size.max_element().max(f32::MIN_POSITIVE) as f64;
    let decimals = (6 - extent.log10().ceil() as i32).clamp(3, 12);
    let scale = 10f64.powi(decimals);
    move |v: f32| (v as f64 * scale).round() / scale
}

/// On a coarse mesh two key points can snap to one vertex, which Sibson coordinates cannot
/// have: a key point whose vertex an earlier one already took is placed at its stretched
/// position instead, at the depth of that vertex.
fn separate_key_points(key_points: &mut [KeyPointFile], default: &Rig, map: &BoxMap, mesh: &Mesh) {
    let r3 = rounding(map.to_size);
    for k in 1..key_points.len() {
        let Some(v) = key_points[k].vertex else {
            continue;
        };
        let taken = key_points[..k].iter().any(|e| e.vertex == Some(v));
        if taken {
            let mut p = map.forward(default.key_points[k].position);
            p.z = mesh.positions[v as usize].z;
            key_points[k].vertex = None;
            key_points[k].position = Some(p.to_array().map(r3));
        }
    }
}

/// The vertex nearest to `p` in (x, y) among those near the front-most surface there.
fn front_vertex(mesh: &Mesh, p: Vec3) -> u32 {
    let d = |q: Vec3| (q.truncate() - p.truncate()).length();
    let best_xy = mesh
        .positions
        .iter()
        .map(|&q| d(q))
        .fold(f32::MAX, f32::min);
    let radius = best_xy + 2.0;
    let front = (mesh.positions.iter())
        .filter(|&&q| d(q) <= radius)
        .map(|q| q.z)
        .fold(f32::MIN, f32::max);
    (0..mesh.positions.len())
        .filter(|&i| d(mesh.positions[i]) <= radius && mesh.positions[i].z >= front - 5.0)
        .min_by(|&a, &b| d(mesh.positions[a]).total_cmp(&d(mesh.positions[b])))
        .unwrap_or(0) as u32
}
