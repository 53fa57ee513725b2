//! A mesh's fixed part on the GPU: indices, per-vertex albedo + gloss and texture coordinates,
//! and the textured parts' images, uploaded once per sequence (only positions and normals
//! change per frame).

use super::gpu::Gpu;
use super::mips::{mip_chain, Layout, Uvs};
use super::RenderError;
use crate::mesh::{is_closed, welded_indices, AlbedoMap, Mesh};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::{Arc, Weak};
use wgpu::util::DeviceExt;

const DEFAULT_ALBEDO: [f32; 3] = [0.5, 0.5, 0.5];
const DEFAULT_GLOSS: f32 = 0.1;

/// One draw call: a range of the index buffer, culled or double sided, with or without an
/// albedo image.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Draw {
    pub range: Range<u32>,
    /// Back faces culled (the range is closed surfaces).
    pub culled: bool,
    /// Index into [`Topology::albedo_groups`]; `None`: vertex colours only.
    pub albedo: Option<usize>,
}

pub(super) struct Topology {
    pub vertex_count: usize,
    /// The index buffer's ranges in draw order: closed surfaces (culled) before open ones
    /// (double sided), each untextured before textured.
    pub draws: Vec<Draw>,
    pub indices: wgpu::Buffer,
    /// `[r, g, b, gloss]` per vertex.
    pub albedo_gloss: wgpu::Buffer,
    /// `[u, v]` per vertex, when any part is textured.
    pub uvs: Option<wgpu::Buffer>,
    /// The albedo images (bind group 2 of the textured pipeline).
    pub albedo_groups: Vec<wgpu::BindGroup>,
}

/// Albedo images on the GPU, uploaded once per image (a batch renders many animations of one
/// rig) and kept while some mesh still holds the image, so a renderer drawing many textured
/// meshes in turn does not keep every image it ever saw.
pub(super) struct AlbedoCache {
    pub layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    /// Keyed by the pixels' digest and the mesh's layout of them ([`Layout`], which shapes the
    /// mip levels), so the same pixels in another `Arc` (a rig loaded again) are not uploaded
    /// twice; beside it every image that used the entry, which goes once no
    /// mesh holds any of them.
    uploaded: HashMap<([u8; 32], [u8; 32]), Upload>,
}

/// One image on the GPU and the images (equal pixels) that use it.
struct Upload {
    users: Vec<Weak<AlbedoMap>>,
    group: wgpu::BindGroup,
}

impl AlbedoCache {
    pub fn new(device: &wgpu::Device) -> Self {
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty,
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("facevo albedo map"),
            entries: &[
                entry(
                    0,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
                entry(
                    1,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                ),
            ],
        });
        // Repeat, as OBJ and glTF texture coordinates do; trilinear, because a face image is
        // usually far larger than the head on a 256² frame.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("facevo albedo"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        AlbedoCache {
            layout,
            sampler,
            uploaded: HashMap::new(),
        }
    }

    /// The bind group of `map` as `layout` puts it on a mesh, uploading it with its mip chain
    /// the first time.
    fn bind_group(
        &mut self,
        gpu: &Gpu,
        map: &Arc<AlbedoMap>,
        layout: &Layout,
    ) -> Result<wgpu::BindGroup, RenderError> {
        let key = (map.digest(), layout.digest());
        if let Some(Upload { users, group }) = self.uploaded.get_mut(&key) {
            if !users
                .iter()
                .any(|u| std::ptr::eq(u.as_ptr(), Arc::as_ptr(map)))
            {
                users.push(Arc::downgrade(map));
            }
            return Ok(group.clone());
        }
        let max = gpu.device.limits().max_texture_dimension_2d;
        if map.width() == 0 || map.height() == 0 || map.width() > max || map.height() > max {
            return Err(RenderError::Mesh(format!(
                "albedo image {} is {}x{}: expected 1 to {max} pixels a side on this adapter",
                map.source(),
                map.width(),
                map.height()
            )));
        }
        if map.rgba().len() != 4 * map.width() as usize * map.height() as usize {
            return Err(RenderError::Mesh(format!(
                "albedo image {} has {} bytes, expected {} for {}x{} RGBA",
                map.source(),
                map.rgba().len(),
                4 * map.width() as usize * map.height() as usize,
                map.width(),
                map.height()
            )));
        }
        let coverage = layout.coverage(map.width(), map.height());
        let levels = mip_chain(map.width(), map.height(), map.rgba(), coverage);
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("facevo albedo map"),
            size: wgpu::Extent3d {
                width: map.width(),
                height: map.height(),
                depth_or_array_layers: 1,
            },
            mip_level_count: levels.len() as u32,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        for (level, (w, h, texels)) in levels.iter().enumerate() {
            gpu.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: level as u32,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                texels,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * w),
                    rows_per_image: Some(*h),
                },
                wgpu::Extent3d {
                    width: *w,
                    height: *h,
                    depth_or_array_layers: 1,
                },
            );
        }
        let view = texture.create_view(&Default::default());
        let group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("facevo albedo map"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        let users = vec![Arc::downgrade(map)];
        (self.uploaded).insert(
            key,
            Upload {
                users,
                group: group.clone(),
            },
        );
        Ok(group)
    }

    /// Frees the images no mesh holds any more (the textures live on while a topology that
    /// was drawn with them does: its bind groups hold them).
    fn release_unused(&mut self) {
        self.uploaded.retain(|_, upload| {
            upload.users.retain(|u| u.strong_count() > 0);
            !upload.users.is_empty()
        });
    }

    /// How many images are on the GPU.
    pub fn len(&self) -> usize {
        self.uploaded.len()
    }
}

impl Topology {
    /// Checks and uploads `mesh`'s indices, colours, gloss, texture coordinates and images
    /// (empty colours / gloss default to mid grey / 0.1).
    pub fn upload(gpu: &Gpu, mesh: &Mesh, albedo: &mut AlbedoCache) -> Result<Self, RenderError> {
        check(mesh)?;
        let (indices, draws, maps) = draw_order(mesh);
        let albedo_gloss: Vec<[f32; 4]> = (0..mesh.positions.len())
            .map(|v| {
                let c = mesh.colors.get(v).copied().unwrap_or(DEFAULT_ALBEDO);
                let g = mesh.gloss.get(v).copied().unwrap_or(DEFAULT_GLOSS);
                [c[0], c[1], c[2], g]
            })
            .collect();
        let buffer = |label, contents: &[u8], usage| {
            gpu.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage,
                })
        };
        albedo.release_unused();
        // Hashed once here for all the images (none: nothing to hash).
        let uvs = Uvs::new(if maps.is_empty() { &[] } else { &mesh.uvs });
        let albedo_groups = (maps.iter().enumerate())
            .map(|(slot, map)| {
                let layout = Layout {
                    uvs: &uvs,
                    corners: image_corners(&indices, &draws, slot),
                };
                albedo.bind_group(gpu, map, &layout)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Topology {
            vertex_count: mesh.positions.len(),
            draws,
            indices: buffer(
                "facevo indices",
                bytemuck::cast_slice(&indices),
                wgpu::BufferUsages::INDEX,
            ),
            albedo_gloss: buffer(
                "facevo albedo+gloss",
                bytemuck::cast_slice(&albedo_gloss),
                wgpu::BufferUsages::VERTEX,
            ),
            uvs: (!maps.is_empty()).then(|| {
                buffer(
                    "facevo uvs",
                    bytemuck::cast_slice(&mesh.uvs),
                    wgpu::BufferUsages::VERTEX,
                )
            }),
            albedo_groups,
        })
    }
}

/// The corners of the triangles drawn with image `slot` (of `draws` over `indices`).
fn image_corners(indices: &[u32], draws: &[Draw], slot: usize) -> Vec<u32> {
    (draws.iter())
        .filter(|d| d.albedo == Some(slot))
        .flat_map(|d| &indices[d.range.start as usize..d.range.end as usize])
        .copied()
        .collect()
}

/// `mesh`'s triangles reordered into draws, the draws, and the albedo images they index. The
/// triangle sets are the groups, plus one of the triangles no group names; a set is closed by
/// [`is_closed`] (over [`welded_indices`], so a textured part split along its texture seams
/// still counts as the closed surface it is). Culling back faces halves lavapipe's work on the
/// default head (whose parts are all closed) and leaves open parts, such as a user's face-only
/// mask, double sided. Closed draws come first, and in each, untextured triangles before each
/// image's.
fn draw_order(mesh: &Mesh) -> (Vec<u32>, Vec<Draw>, Vec<Arc<AlbedoMap>>) {
    let (maps, slots) = mesh.albedo_slots();
    // The ungrouped triangles (the last set) have no image.
    let slots = slots.into_iter().chain([None]);
    // Closedness over the welded surface, its index lists built once.
    let welded = Mesh {
        indices: welded_indices(&mesh.seams, &mesh.indices).into_owned(),
        ..Mesh::default()
    };
    // Index lists keyed by (double sided, image slot + 1): sorted, that is the draw order.
    let mut lists: std::collections::BTreeMap<(bool, usize), Vec<u32>> = Default::default();
    for (set, slot) in mesh.triangle_sets().iter().zip(slots) {
        if set.is_empty() {
            continue;
        }
        let closed = is_closed(&welded.corner_indices(set));
        let key = (!closed, slot.map_or(0, |s| s + 1));
        lists
            .entry(key)
            .or_default()
            .extend(mesh.corner_indices(set));
    }
    let mut all = Vec::new();
    let mut draws = Vec::new();
    for ((double_sided, slot), mut list) in lists {
        // Triangle order for lavapipe's vertex cache (it shades each index batch's distinct
        // vertices once): 0.65 vertex shadings per triangle on the default head instead of
        // 1.66, 3–6 % less CPU per frame (docs/performance.md). Same pixels, but for depth ties.
        meshopt::optimize_vertex_cache_in_place(&mut list, mesh.positions.len());
        let start = all.len() as u32;
        all.extend(list);
        draws.push(Draw {
            range: start..all.len() as u32,
            culled: !double_sided,
            albedo: slot.checked_sub(1),
        });
    }
    (all, draws, maps)
}

fn check(mesh: &Mesh) -> Result<(), RenderError> {
    let n = mesh.positions.len();
    let bad = |m: String| Err(RenderError::Mesh(m));
    if n == 0 || mesh.indices.is_empty() {
        return bad(format!(
            "{} vertices and {} indices: nothing to draw",
            n,
            mesh.indices.len()
        ));
    }
    if !mesh.indices.len().is_multiple_of(3) {
        return bad(format!(
            "{} indices is not a multiple of 3",
            mesh.indices.len()
        ));
    }
    if let Some((i, v)) = mesh
        .indices
        .iter()
        .enumerate()
        .find(|(_, &v)| v as usize >= n)
    {
        return bad(format!("index {i} is {v} but there are only {n} vertices"));
    }
    for (field, len) in [("colors", mesh.colors.len()), ("gloss", mesh.gloss.len())] {
        if len != 0 && len != n {
            return bad(format!(
                "{field} has {len} entries, expected {n} (one per vertex) or 0"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topology_problems_are_named() {
        let mut m = Mesh {
            positions: vec![glam::Vec3::ZERO; 3],
            indices: vec![0, 1, 3],
            ..Default::default()
        };
        let e = check(&m).unwrap_err().to_string();
        assert!(e.contains("index 2 is 3"), "{e}");
        m.indices = vec![0, 1, 2];
        m.gloss = vec![0.5];
        assert!(check(&m).unwrap_err().to_string().contains("gloss has 1"));
        m.gloss.clear();
        assert!(check(&m).is_ok());
    }

    #[test]
    fn triangles_are_ordered_for_the_vertex_cache() {
        // A 60×60-quad grid with its triangles scattered (taken 2,311 apart, coprime to the
        // 7,200 triangles): every vertex shaded about once per triangle that uses it, far above
        // the ~0.6 per triangle an ordered grid needs.
        let n = 61;
        let mut triangles: Vec<[u32; 3]> = Vec::new();
        for y in 0..n - 1 {
            for x in 0..n - 1 {
                let v = y * n + x;
                triangles.push([v, v + 1, v + n]);
                triangles.push([v + 1, v + n + 1, v + n]);
            }
        }
        let scattered: Vec<[u32; 3]> = (0..triangles.len())
            .map(|k| triangles[k * 2311 % triangles.len()])
            .collect();
        let m = Mesh {
            positions: vec![glam::Vec3::ZERO; (n * n) as usize],
            indices: scattered.concat(),
            ..Default::default()
        };
        let acmr = |i: &[u32]| meshopt::analyze_vertex_cache(i, m.positions.len(), 16, 0, 0).acmr;
        let (ordered, _, _) = draw_order(&m);
        assert!(acmr(&m.indices) > 1.5, "{}", acmr(&m.indices));
        assert!(acmr(&ordered) < 0.8, "{}", acmr(&ordered));
    }

    fn draw(range: Range<u32>, culled: bool, albedo: Option<usize>) -> Draw {
        Draw {
            range,
            culled,
            albedo,
        }
    }

    #[test]
    fn textured_groups_are_their_own_draws_and_seams_do_not_open_a_surface() {
        use crate::mesh::Group;
        let tetra = [0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3];
        // The same tetrahedron twice: plain (vertices 0–3), then textured with vertex 3 split
        // into 3 and 4 along a texture seam (its last face uses the copy).
        let mut indices = tetra.to_vec();
        indices.extend([4, 6, 5, 4, 5, 7, 5, 6, 7, 6, 4, 8]);
        let map = Arc::new(AlbedoMap::new("t.png", 1, 1, vec![255; 4]));
        let m = Mesh {
            positions: vec![glam::Vec3::ZERO; 9],
            uvs: vec![[0.0; 2]; 9],
            seams: vec![vec![7, 8]],
            indices,
            groups: vec![
                Group {
                    name: "plain".into(),
                    vertices: 0..4,
                    triangles: 0..4,
                    albedo: None,
                },
                Group {
                    name: "textured".into(),
                    vertices: 4..9,
                    triangles: 4..8,
                    albedo: Some(map.clone()),
                },
            ],
            ..Default::default()
        };
        let (_, draws, maps) = draw_order(&m);
        assert_eq!(maps.len(), 1);
        assert!(Arc::ptr_eq(&maps[0], &map));
        assert_eq!(
            draws,
            [draw(0..12, true, None), draw(12..24, true, Some(0))]
        );
        // Without the seam the split tetrahedron has a hole and is drawn double sided.
        let unwelded = Mesh {
            seams: Vec::new(),
            ..m
        };
        assert!(!draw_order(&unwelded).1[1].culled);
    }

    #[test]
    fn closed_groups_come_first_and_open_ones_keep_their_triangles() {
        use crate::mesh::Group;
        let tetra = [0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3];
        // An open triangle (group "open"), then a closed tetrahedron, then one ungrouped triangle.
        let mut indices = vec![4, 5, 6];
        indices.extend(tetra);
        indices.extend([4, 6, 7]);
        let m = Mesh {
            positions: vec![glam::Vec3::ZERO; 8],
            indices,
            groups: vec![
                Group {
                    name: "open".into(),
                    vertices: 4..7,
                    triangles: 0..1,
                    albedo: None,
                },
                Group {
                    name: "tetra".into(),
                    vertices: 0..4,
                    triangles: 1..5,
                    albedo: None,
                },
            ],
            ..Default::default()
        };
        let (ordered, draws, maps) = draw_order(&m);
        let closed = 12;
        assert!(maps.is_empty());
        assert_eq!(draws, [draw(0..12, true, None), draw(12..18, false, None)]);
        // Reordered for the vertex cache: the same triangles, each with its own winding.
        let triangles = |i: &[u32]| {
            let mut t: Vec<[u32; 3]> = i.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
            t.sort();
            t
        };
        assert_eq!(triangles(&ordered[..closed]), triangles(&tetra));
        assert_eq!(
            triangles(&ordered[closed..]),
            triangles(&[4, 5, 6, 4, 6, 7])
        );
        // Without groups the whole mesh is one set: open here, so nothing is culled.
        let whole = Mesh {
            groups: Vec::new(),
            ..m
        };
        let (_, draws, _) = draw_order(&whole);
        assert!(draws.iter().all(|d| !d.culled), "{draws:?}");
    }
}
