//! Batched, pipelined rendering of a posed sequence.
//!
//! Frames go to the GPU `frames_per_batch` at a time in one submission: per frame a shadow-map
//! pass, the lit pass into the shared target, a copy of it into the batch's readback buffer and,
//! with depth, a view-depth pass and its copy.
//! Two batches are in flight: while batch k renders and reads back, the stream pulls batch k+1
//! from the caller's iterator (its posing runs then) and submits it; a caller encoding the frames
//! it received overlaps the GPU the same way.

use super::lights::{Globals, ShadowBounds};
use super::readback::{copy_image, image_bytes, unpack_frame};
use super::topology::Topology;
use super::{Camera, PosedFrame, RenderError, Renderer};
use crate::frame::Frame;
use crate::mesh::Mesh;
use std::collections::VecDeque;
use std::iter::Fuse;
use std::sync::mpsc;

/// Bytes of one vertex's position or normal (`Vec3` as three `f32`).
const VEC3_BYTES: u64 = 12;
const F32_BYTES: u64 = 4;

/// Rendered frames of a sequence, in input order; see [`Renderer::render_sequence`].
/// After an error item the stream ends.
pub struct FrameStream<'r, I> {
    renderer: &'r mut Renderer,
    frames: Fuse<I>,
    topology: Topology,
    /// Frames per batch (at most `frames_per_batch`, fewer for short sequences).
    batch_len: u32,
    slots: Vec<Slot>,
    batches_submitted: usize,
    frames_pulled: usize,
    in_flight: VecDeque<InFlight>,
    ready: VecDeque<Frame>,
    finished: bool,
    /// Zero creases for frames that carry none.
    no_creases: Vec<f32>,
}

/// GPU buffers of one batch; two slots alternate. The readback buffer holds the batch's
/// images (padded rows), then, with depth, its depth images.
struct Slot {
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    creases: wgpu::Buffer,
    readback: wgpu::Buffer,
}

struct InFlight {
    slot: usize,
    frames: u32,
    bytes: u64,
    submission: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

impl<'r, I: Iterator<Item = PosedFrame>> FrameStream<'r, I> {
    pub(super) fn new(
        renderer: &'r mut Renderer,
        mesh: &Mesh,
        camera: &Camera,
        frames: I,
    ) -> Result<Self, RenderError> {
        let s = &renderer.settings;
        let n = mesh.positions.len() as u64;
        let max = renderer.gpu.device.limits().max_buffer_size;
        if n * VEC3_BYTES * s.frames_per_batch as u64 > max {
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
        let gpu = &renderer.gpu;
        let topology = Topology::upload(gpu, mesh)?;
        let (min, max) = mesh
            .bounds()
            .ok_or_else(|| RenderError::Mesh("no vertices".into()))?;
        let bounds = ShadowBounds::of_box(min, max);
        let aspect = s.width as f32 / s.height as f32;
        gpu.queue.write_buffer(
            &renderer.pipelines.globals,
            0,
            bytemuck::bytes_of(&Globals::new(camera, aspect, bounds, s.shadows)),
        );
        Ok(FrameStream {
            renderer,
            frames: frames.fuse(),
            topology,
            batch_len,
            slots: Vec::new(),
            batches_submitted: 0,
            frames_pulled: 0,
            in_flight: VecDeque::new(),
            ready: VecDeque::new(),
            finished: false,
            no_creases: vec![0.0; n as usize],
        })
    }

    /// Bytes of one padded image in a readback buffer.
    fn image_bytes(&self) -> u64 {
        let s = &self.renderer.settings;
        image_bytes(s.width, s.height)
    }

    fn make_slot(&self) -> Slot {
        let (device, s) = (&self.renderer.gpu.device, &self.renderer.settings);
        let per_frame = self.topology.vertex_count as u64 * self.batch_len as u64;
        let vertices = |label, bytes: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: per_frame * bytes,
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
            positions: vertices("facevo positions", VEC3_BYTES),
            normals: vertices("facevo normals", VEC3_BYTES),
            creases: vertices("facevo creases", F32_BYTES),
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
        let n = self.topology.vertex_count;
        let frame_bytes = n as u64 * VEC3_BYTES;
        let mut count = 0u32;
        while count < self.batch_len {
            let Some(posed) = self.frames.next() else {
                break;
            };
            for (what, len) in [
                ("positions", posed.positions.len()),
                ("normals", posed.normals.len()),
                ("creases", posed.creases.len()),
            ] {
                if len != n && !(what == "creases" && len == 0) {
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
            let creases: &[f32] = if posed.creases.is_empty() {
                &self.no_creases
            } else {
                &posed.creases
            };
            let crease_offset = count as u64 * n as u64 * F32_BYTES;
            queue.write_buffer(&slot.creases, crease_offset, bytemuck::cast_slice(creases));
            self.frames_pulled += 1;
            count += 1;
        }
        if count == 0 {
            return Ok(false);
        }
        let (gpu, p) = (&self.renderer.gpu, &self.renderer.pipelines);
        let slot = &self.slots[slot_index];
        let image_bytes = self.image_bytes();
        let depth_base = image_bytes * self.batch_len as u64;
        let t = &self.topology;
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        for k in 0..count as u64 {
            let range = k * frame_bytes..(k + 1) * frame_bytes;
            if let Some(shadow) = &p.shadow {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("facevo shadow map"),
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &p.shadow_map,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    ..Default::default()
                });
                pass.set_bind_group(0, &p.globals_group, &[]);
                pass.set_vertex_buffer(0, slot.positions.slice(range.clone()));
                pass.set_index_buffer(t.indices.slice(..), wgpu::IndexFormat::Uint32);
                shadow.draw(&mut pass, t.closed.clone(), t.open.clone());
            }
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
            pass.set_bind_group(0, &p.globals_group, &[]);
            pass.set_bind_group(1, &p.shadow_group, &[]);
            pass.set_vertex_buffer(0, slot.positions.slice(range.clone()));
            pass.set_vertex_buffer(1, slot.normals.slice(range.clone()));
            pass.set_vertex_buffer(2, t.albedo_gloss.slice(..));
            let creases = k * n as u64 * F32_BYTES..(k + 1) * n as u64 * F32_BYTES;
            pass.set_vertex_buffer(3, slot.creases.slice(creases));
            pass.set_index_buffer(t.indices.slice(..), wgpu::IndexFormat::Uint32);
            p.shade.draw(&mut pass, t.closed.clone(), t.open.clone());
            drop(pass);
            copy_image(&mut encoder, &p.color.0, &slot.readback, k * image_bytes);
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
                pass.set_bind_group(0, &p.globals_group, &[]);
                pass.set_vertex_buffer(0, slot.positions.slice(range));
                pass.set_index_buffer(t.indices.slice(..), wgpu::IndexFormat::Uint32);
                pipeline.draw(&mut pass, t.closed.clone(), t.open.clone());
                drop(pass);
                copy_image(
                    &mut encoder,
                    texture,
                    &slot.readback,
                    depth_base + k * image_bytes,
                );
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
        let image_bytes = self.image_bytes() as usize;
        let depth_base = image_bytes * self.batch_len as usize;
        for k in 0..batch.frames as usize {
            let depth = s.depth.then_some(depth_base + k * image_bytes);
            let frame = unpack_frame(&data, s.width, s.height, k * image_bytes, depth);
            self.ready.push_back(frame);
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
