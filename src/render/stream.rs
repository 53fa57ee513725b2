//! Batched, pipelined rendering of a posed sequence.
//!
//! Frames go to the GPU `frames_per_batch` at a time in one submission: per frame a render pass
//! into the shared target and a copy of it into the batch's readback buffer.
//! Two batches are in flight: while batch k renders and reads back, the stream pulls batch k+1
//! from the caller's iterator (its posing runs then) and submits it; a caller encoding the frames
//! it received overlaps the GPU the same way.

use super::pipeline::Globals;
use super::{Camera, PosedFrame, RenderError, Renderer};
use crate::frame::Frame;
use crate::mesh::Mesh;
use std::collections::VecDeque;
use std::iter::Fuse;
use std::sync::mpsc;
use wgpu::util::DeviceExt;

const BYTES_PER_TEXEL: u32 = 4; // Rgba8UnormSrgb and R32Float alike
const DEFAULT_ALBEDO: [f32; 3] = [0.5, 0.5, 0.5];
const DEFAULT_GLOSS: f32 = 0.1;

/// Rendered frames of a sequence, in input order; see [`Renderer::render_sequence`].
/// After an error item the stream ends.
pub struct FrameStream<'r, I> {
    renderer: &'r mut Renderer,
    frames: Fuse<I>,
    vertex_count: usize,
    index_count: u32,
    indices: wgpu::Buffer,
    albedo_gloss: wgpu::Buffer,
    /// Frames per batch (at most `frames_per_batch`, fewer for short sequences).
    batch_len: u32,
    slots: Vec<Slot>,
    batches_submitted: usize,
    frames_pulled: usize,
    in_flight: VecDeque<InFlight>,
    ready: VecDeque<Frame>,
    finished: bool,
}

/// GPU buffers of one batch; two slots alternate. The readback buffer holds the batch's
/// images (padded rows), then, with depth, its depth images.
struct Slot {
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    readback: wgpu::Buffer,
}

struct InFlight {
    slot: usize,
    frames: u32,
    bytes: u64,
    submission: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

/// Row pitch of a readback: `width * 4` rounded up to 256 bytes (`COPY_BYTES_PER_ROW_ALIGNMENT`).
fn padded_row_bytes(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * BYTES_PER_TEXEL).div_ceil(align) * align
}

fn check_topology(mesh: &Mesh) -> Result<(), RenderError> {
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

impl<'r, I: Iterator<Item = PosedFrame>> FrameStream<'r, I> {
    pub(super) fn new(
        renderer: &'r mut Renderer,
        topology: &Mesh,
        camera: &Camera,
        frames: I,
    ) -> Result<Self, RenderError> {
        check_topology(topology)?;
        let n = topology.positions.len();
        let s = &renderer.settings;
        let per_frame = n as u64 * 12;
        let max = renderer.gpu.device.limits().max_buffer_size;
        if per_frame * s.frames_per_batch as u64 > max {
            return Err(RenderError::Mesh(format!(
                "{n} vertices × {} frames per batch exceed the adapter's {max}-byte buffer limit; \
                 lower frames_per_batch",
                s.frames_per_batch
            )));
        }
        let batch_len = match frames.size_hint() {
            (_, Some(upper)) => (upper.max(1) as u32).min(s.frames_per_batch),
            _ => s.frames_per_batch,
        };
        let albedo_gloss: Vec<[f32; 4]> = (0..n)
            .map(|v| {
                let c = topology.colors.get(v).copied().unwrap_or(DEFAULT_ALBEDO);
                let g = topology.gloss.get(v).copied().unwrap_or(DEFAULT_GLOSS);
                [c[0], c[1], c[2], g]
            })
            .collect();
        let gpu = &renderer.gpu;
        let indices = gpu
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("facevo indices"),
                contents: bytemuck::cast_slice(&topology.indices),
                usage: wgpu::BufferUsages::INDEX,
            });
        let albedo_gloss = gpu
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("facevo albedo+gloss"),
                contents: bytemuck::cast_slice(&albedo_gloss),
                usage: wgpu::BufferUsages::VERTEX,
            });
        let aspect = s.width as f32 / s.height as f32;
        gpu.queue.write_buffer(
            &renderer.pipelines.globals,
            0,
            bytemuck::bytes_of(&Globals::new(camera, aspect)),
        );
        Ok(FrameStream {
            index_count: topology.indices.len() as u32,
            renderer,
            frames: frames.fuse(),
            vertex_count: n,
            indices,
            albedo_gloss,
            batch_len,
            slots: Vec::new(),
            batches_submitted: 0,
            frames_pulled: 0,
            in_flight: VecDeque::new(),
            ready: VecDeque::new(),
            finished: false,
        })
    }

    /// Bytes of one padded image in a readback buffer.
    fn image_bytes(&self) -> u64 {
        let s = &self.renderer.settings;
        padded_row_bytes(s.width) as u64 * s.height as u64
    }

    fn make_slot(&self) -> Slot {
        let (device, s) = (&self.renderer.gpu.device, &self.renderer.settings);
        let vertex_bytes = self.vertex_count as u64 * 12 * self.batch_len as u64;
        let vertices = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: vertex_bytes,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let images = self.image_bytes() * self.batch_len as u64;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("facevo readback"),
            size: images * if s.depth { 2 } else { 1 },
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Slot {
            positions: vertices("facevo positions"),
            normals: vertices("facevo normals"),
            readback,
        }
    }

    /// Pulls up to one batch from the caller and submits it; false when the input is exhausted.
    fn submit_next_batch(&mut self) -> Result<bool, RenderError> {
        let slot_index = self.batches_submitted % 2;
        if self.slots.len() <= slot_index {
            let slot = self.make_slot();
            self.slots.push(slot);
        }
        let n = self.vertex_count;
        let frame_bytes = n as u64 * 12;
        let mut count = 0u32;
        while count < self.batch_len {
            let Some(posed) = self.frames.next() else {
                break;
            };
            for (what, len) in [
                ("positions", posed.positions.len()),
                ("normals", posed.normals.len()),
            ] {
                if len != n {
                    return Err(RenderError::PosedFrame {
                        frame: self.frames_pulled,
                        problem: format!(
                            "{len} {what}, expected {n} (the topology's vertex count)"
                        ),
                    });
                }
            }
            let slot = &self.slots[slot_index];
            let queue = &self.renderer.gpu.queue;
            let offset = count as u64 * frame_bytes;
            queue.write_buffer(
                &slot.positions,
                offset,
                bytemuck::cast_slice(&posed.positions),
            );
            queue.write_buffer(&slot.normals, offset, bytemuck::cast_slice(&posed.normals));
            self.frames_pulled += 1;
            count += 1;
        }
        if count == 0 {
            return Ok(false);
        }
        let (gpu, p, s) = (
            &self.renderer.gpu,
            &self.renderer.pipelines,
            &self.renderer.settings,
        );
        let slot = &self.slots[slot_index];
        let pitch = padded_row_bytes(s.width);
        let image_bytes = self.image_bytes();
        let depth_base = image_bytes * self.batch_len as u64;
        let copy = |encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture, offset: u64| {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &slot.readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset,
                        bytes_per_row: Some(pitch),
                        rows_per_image: Some(s.height),
                    },
                },
                wgpu::Extent3d {
                    width: s.width,
                    height: s.height,
                    depth_or_array_layers: 1,
                },
            );
        };
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        for k in 0..count as u64 {
            let range = k * frame_bytes..(k + 1) * frame_bytes;
            let (view, resolve_target, store) = match &p.msaa_color {
                Some(msaa) => (msaa, Some(&p.color.1), wgpu::StoreOp::Discard),
                None => (&p.color.1, None, wgpu::StoreOp::Store),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("facevo shade"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(p.clear),
                        store,
                    },
                })],
                depth_stencil_attachment: Some(depth_attachment(&p.shade_depth)),
                ..Default::default()
            });
            pass.set_pipeline(&p.shade);
            pass.set_bind_group(0, &p.bind_group, &[]);
            pass.set_vertex_buffer(0, slot.positions.slice(range.clone()));
            pass.set_vertex_buffer(1, slot.normals.slice(range.clone()));
            pass.set_vertex_buffer(2, self.albedo_gloss.slice(..));
            pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..self.index_count, 0, 0..1);
            drop(pass);
            copy(&mut encoder, &p.color.0, k * image_bytes);
            if let (Some(pipeline), Some((texture, view)), Some(depth)) =
                (&p.depth, &p.view_depth, &p.view_depth_depth)
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("facevo view depth"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target: None,
                        // 0 marks background: every visible surface lies beyond the near plane.
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: Some(depth_attachment(depth)),
                    ..Default::default()
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &p.bind_group, &[]);
                pass.set_vertex_buffer(0, slot.positions.slice(range));
                pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..self.index_count, 0, 0..1);
                drop(pass);
                copy(&mut encoder, texture, depth_base + k * image_bytes);
            }
        }
        let submission = gpu.queue.submit([encoder.finish()]);
        let (tx, mapped) = mpsc::channel();
        let bytes = slot.readback.size();
        slot.readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                let _ = tx.send(result);
            });
        self.in_flight.push_back(InFlight {
            slot: slot_index,
            frames: count,
            bytes,
            submission,
            mapped,
        });
        self.batches_submitted += 1;
        Ok(true)
    }

    /// Waits for the oldest batch and moves its frames into `ready`.
    fn read_back(&mut self, batch: InFlight) -> Result<(), RenderError> {
        let (gpu, s) = (&self.renderer.gpu, &self.renderer.settings);
        gpu.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(batch.submission),
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mapped = match batch.mapped.try_recv() {
            Ok(r) => r,
            // The callback may run on the next poll after the submission retires.
            Err(_) => {
                let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
                batch
                    .mapped
                    .recv()
                    .map_err(|e| RenderError::Readback(e.to_string()))?
            }
        };
        mapped.map_err(|e| RenderError::Readback(e.to_string()))?;
        let slot = &self.slots[batch.slot];
        let data = slot
            .readback
            .slice(..batch.bytes)
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let pitch = padded_row_bytes(s.width) as usize;
        let row = s.width as usize * BYTES_PER_TEXEL as usize;
        let layer_bytes = pitch * s.height as usize;
        let depth_base = layer_bytes * self.batch_len as usize;
        for layer in 0..batch.frames as usize {
            let rows = |base: usize| {
                data[base + layer * layer_bytes..base + (layer + 1) * layer_bytes]
                    .chunks_exact(pitch)
                    .map(|r| &r[..row])
            };
            let rgba: Vec<u8> = rows(0).flatten().copied().collect();
            let depth = s.depth.then(|| {
                rows(depth_base)
                    .flat_map(|r| r.chunks_exact(4))
                    .map(|b| match f32::from_le_bytes([b[0], b[1], b[2], b[3]]) {
                        d if d > 0.0 => d,
                        _ => f32::INFINITY,
                    })
                    .collect()
            });
            self.ready.push_back(Frame {
                width: s.width,
                height: s.height,
                rgba,
                depth,
            });
        }
        drop(data);
        slot.readback.unmap();
        Ok(())
    }

    fn advance(&mut self) -> Result<(), RenderError> {
        while self.in_flight.len() < 2 && self.submit_next_batch()? {}
        if let Some(batch) = self.in_flight.pop_front() {
            self.read_back(batch)?;
        }
        Ok(())
    }
}

fn depth_attachment(view: &wgpu::TextureView) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load: wgpu::LoadOp::Clear(1.0),
            store: wgpu::StoreOp::Discard,
        }),
        stencil_ops: None,
    }
}

impl<I: Iterator<Item = PosedFrame>> Iterator for FrameStream<'_, I> {
    type Item = Result<Frame, RenderError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(frame) = self.ready.pop_front() {
                return Some(Ok(frame));
            }
            if self.finished {
                return None;
            }
            if let Err(e) = self.advance() {
                self.finished = true;
                return Some(Err(e));
            }
            if self.ready.is_empty() && self.in_flight.is_empty() {
                self.finished = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_the_copy_alignment() {
        assert_eq!(padded_row_bytes(64), 256);
        assert_eq!(padded_row_bytes(65), 512);
        assert_eq!(padded_row_bytes(100), 512);
        assert_eq!(padded_row_bytes(1), 256);
    }

    #[test]
    fn topology_problems_are_named() {
        let mut m = Mesh {
            positions: vec![glam::Vec3::ZERO; 3],
            indices: vec![0, 1, 3],
            ..Default::default()
        };
        let e = check_topology(&m).unwrap_err().to_string();
        assert!(e.contains("index 2 is 3"), "{e}");
        m.indices = vec![0, 1, 2];
        m.gloss = vec![0.5];
        assert!(check_topology(&m)
            .unwrap_err()
            .to_string()
            .contains("gloss has 1"));
        m.gloss.clear();
        assert!(check_topology(&m).is_ok());
    }
}
