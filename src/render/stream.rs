//! Batched, pipelined rendering of a posed sequence.
//!
//! Frames go to the GPU `frames_per_batch` at a time in one submission: per frame a shadow-map
//! pass, the lit pass into the shared target, a copy of it into the batch's readback buffer and,
//! with depth, a view-depth pass and its copy.
//! Two batches are in flight: while batch k renders and reads back, the stream pulls batch k+1
//! from the caller's iterator (its posing runs then) and submits it; a caller encoding the frames
//! it received overlaps the GPU the same way.

use super::lights::{Globals, ShadowBounds};
use super::pipeline::FrameBuffers;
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
        // A batch's images share one readback buffer: large frames go fewer to a batch (eight
        // 4096² frames are twice lavapipe's 256 MiB buffer limit).
        let per_frame = image_bytes(s.width, s.height) * if s.depth { 2 } else { 1 };
        let fit = (max / per_frame).min(u64::from(u32::MAX)) as u32;
        if fit == 0 {
            return Err(RenderError::Settings {
                field: "size",
                value: format!("{}x{}", s.width, s.height),
                expected: format!(
                    "a frame whose readback fits the adapter's {max}-byte buffer limit"
                ),
            });
        }
        let batch_len = batch_len.min(fit);
        let gpu = &renderer.gpu;
        let topology = Topology::upload(gpu, mesh, &mut renderer.pipelines.albedo)?;
        if !topology.albedo_groups.is_empty() {
            renderer.pipelines.shade.ensure_textured(&gpu.device);
        }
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
        let slot = self.batches_submitted % 2;
        if self.slots.len() <= slot {
            let new = self.make_slot();
            self.slots.push(new);
        }
        let count = self.upload_batch(slot)?;
        if count == 0 {
            return Ok(false);
        }
        let encoder = self.encode_batch(slot, count);
        let gpu = &self.renderer.gpu;
        let submission = gpu.queue.submit([encoder.finish()]);
        let readback = &self.slots[slot].readback;
        let (tx, mapped) = mpsc::channel();
        readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                let _ = tx.send(result);
            });
        self.in_flight.push_back(InFlight {
            slot,
            frames: count,
            bytes: readback.size(),
            submission,
            mapped,
        });
        self.batches_submitted += 1;
        Ok(true)
    }

    /// Pulls up to `batch_len` posed frames and writes their vertex data into `slot`'s buffers;
    /// returns how many.
    fn upload_batch(&mut self, slot: usize) -> Result<u32, RenderError> {
        let n = self.topology.vertex_count;
        let mut count = 0u32;
        while count < self.batch_len {
            let Some(posed) = self.frames.next() else {
                break;
            };
            check_posed(&posed, n, self.frames_pulled)?;
            let (slot, queue) = (&self.slots[slot], &self.renderer.gpu.queue);
            let k = count as u64;
            queue.write_buffer(
                &slot.positions,
                k * n as u64 * VEC3_BYTES,
                bytemuck::cast_slice(&posed.positions),
            );
            queue.write_buffer(
                &slot.normals,
                k * n as u64 * VEC3_BYTES,
                bytemuck::cast_slice(&posed.normals),
            );
            let creases: &[f32] = if posed.creases.is_empty() {
                &self.no_creases
            } else {
                &posed.creases
            };
            queue.write_buffer(
                &slot.creases,
                k * n as u64 * F32_BYTES,
                bytemuck::cast_slice(creases),
            );
            self.frames_pulled += 1;
            count += 1;
        }
        Ok(count)
    }

    /// Records the passes of `count` frames in `slot` and the copies into its readback buffer.
    fn encode_batch(&self, slot: usize, count: u32) -> wgpu::CommandEncoder {
        let (gpu, p) = (&self.renderer.gpu, &self.renderer.pipelines);
        let slot = &self.slots[slot];
        let n = self.topology.vertex_count as u64;
        let image_bytes = self.image_bytes();
        let depth_base = image_bytes * self.batch_len as u64;
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        for k in 0..count as u64 {
            let vec3s = k * n * VEC3_BYTES..(k + 1) * n * VEC3_BYTES;
            let frame = FrameBuffers {
                topology: &self.topology,
                positions: slot.positions.slice(vec3s.clone()),
                normals: slot.normals.slice(vec3s),
                creases: slot
                    .creases
                    .slice(k * n * F32_BYTES..(k + 1) * n * F32_BYTES),
            };
            if let Some(shadow) = &p.shadow {
                shadow.encode(&mut encoder, &p.globals_group, &frame);
            }
            p.shade.encode(&mut encoder, &p.globals_group, &frame);
            copy_image(
                &mut encoder,
                &p.shade.color,
                &slot.readback,
                k * image_bytes,
            );
            if let Some(depth) = &p.depth {
                depth.encode(&mut encoder, &p.globals_group, &frame);
                let offset = depth_base + k * image_bytes;
                copy_image(&mut encoder, &depth.image, &slot.readback, offset);
            }
        }
        encoder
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
            let frame = unpack_frame(
                &data,
                s.width,
                s.height,
                k * image_bytes,
                depth,
                s.background,
            );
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

/// Checks that a posed frame (the `index`-th of the sequence) fits the uploaded topology of `n`
/// vertices (creases may be empty: none this frame).
fn check_posed(posed: &PosedFrame, n: usize, index: usize) -> Result<(), RenderError> {
    for (what, len) in [
        ("positions", posed.positions.len()),
        ("normals", posed.normals.len()),
        ("creases", posed.creases.len()),
    ] {
        if len != n && !(what == "creases" && len == 0) {
            return Err(RenderError::PosedFrame {
                frame: index,
                problem: format!("{len} {what}, expected {n} (the topology's vertex count)"),
            });
        }
    }
    Ok(())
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
