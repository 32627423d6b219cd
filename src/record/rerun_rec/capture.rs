//! What the time loop does for the recording: copy the numbers the recording needs out of
//! each [`Frame`] into a [`RawBlock`] of plain vectors (no Rerun types, no allocation once
//! the vectors have grown). Full blocks go to the writer thread (`sink`), which turns them
//! into columns (`blocks`), encodes, compresses and writes them beside the run.

use crate::observe::design::Field;
use crate::observe::{Frame, WheelSample};

/// The raw block is handed over when it holds this many steps ...
pub const BLOCK_STEPS: usize = 8192;
/// ... or this many bytes of samples, whichever comes first (with `--every-step` the spatial
/// state fills a block long before it has [`BLOCK_STEPS`] steps).
pub const BLOCK_BYTES: usize = 8 << 20;
/// The first block, and toward the planned end every block, holds at most this many steps:
/// the first so that the time loop starts filling it while the writer makes the full-size
/// blocks that follow ready (`RawBlock::prepare`); toward the end each block takes half
/// the steps left, down to this, so that when the time loop ends the writer has a block or
/// two of about this size left to encode instead of one of up to [`BLOCK_STEPS`].
pub const SMALL_BLOCK_STEPS: usize = 1024;

/// Steps a block whose first step is `first` holds before it is handed over, in a run of
/// `planned` steps (rows `0..=planned`): [`SMALL_BLOCK_STEPS`] for the first, then
/// [`BLOCK_STEPS`], or half the rows left when that is less, down to [`SMALL_BLOCK_STEPS`].
pub fn block_steps(first: u64, planned: u64) -> usize {
    if first == 0 {
        return SMALL_BLOCK_STEPS;
    }
    let left = planned.saturating_add(1).saturating_sub(first);
    let half = usize::try_from(left.div_ceil(2)).unwrap_or(usize::MAX);
    half.clamp(SMALL_BLOCK_STEPS, BLOCK_STEPS)
}

/// What each step and frame of a run puts into a block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockContent {
    pub wheels: usize,
    /// Cars of a vehicle run (none for moving loads): with them, contact forces per step and
    /// the cars' DOFs and positions per frame.
    pub cars: usize,
    pub probes: usize,
    /// Rail nodes and sleepers of the track.
    pub nodes: usize,
    pub sleepers: usize,
}

/// What a full block holds: the room a prepared block has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockShape {
    pub content: BlockContent,
    /// Rows of the series (steps) in a full block.
    pub steps: usize,
    /// Spatial frames among them, and those of them that carry the design fields.
    pub frames: usize,
    pub design_frames: usize,
}

impl BlockContent {
    /// Vehicle mode (a vehicle run has at least one car).
    fn vehicle(&self) -> bool {
        self.cars > 0
    }
}

impl BlockShape {
    /// The shape of a full block of a run whose steps and frames hold `content`, sampling
    /// the spatial state every `every` steps and the design fields every `design_every`
    /// steps: [`BLOCK_STEPS`] steps, or fewer when the samples reach [`BLOCK_BYTES`] first
    /// (as [`RawBlock::bytes`] counts them).
    pub fn new(content: BlockContent, every: u64, design_every: u64) -> BlockShape {
        let c = &content;
        let f = std::mem::size_of::<f64>();
        let per_step =
            (2 + 3 * c.wheels + usize::from(c.vehicle()) * c.wheels + 9) * f + 6 * c.probes * f;
        let per_frame = 2 * f
            + (c.nodes + 2 * c.sleepers) * f
            + c.wheels * std::mem::size_of::<WheelSample>()
            + c.cars * (crate::model::vehicle::dof::N + 1) * f;
        let per_design_frame = 5 * c.nodes * f
            + c.wheels * std::mem::size_of::<Option<f64>>()
            + std::mem::size_of::<usize>();
        let every = usize::try_from(every.max(1)).unwrap_or(usize::MAX);
        let design_every = usize::try_from(design_every.max(1)).unwrap_or(usize::MAX);
        // Frames that are design frames: steps that are multiples of both intervals.
        let design = (every / gcd(every, design_every)).saturating_mul(design_every);
        // The fewest bytes `n` steps can hold (the fewest frames among them): a block is
        // handed over at the latest at the least `n` for which this reaches BLOCK_BYTES.
        let bytes = |n: usize| {
            n.saturating_mul(per_step)
                .saturating_add((n / every).saturating_mul(per_frame))
                .saturating_add((n / design).saturating_mul(per_design_frame))
        };
        let (mut lo, mut hi) = (1, BLOCK_STEPS);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if bytes(mid) >= BLOCK_BYTES {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        // Frames among `lo` steps: at most `lo / every + 1`, one more for the last planned
        // step.
        let frames = lo / every + 2;
        BlockShape {
            content,
            steps: lo,
            frames,
            design_frames: frames.min(lo / design + 2),
        }
    }
}

/// One block of samples, as copied in the time loop.
#[derive(Default)]
pub struct RawBlock {
    /// Every step: the step index and time, s.
    pub steps: Vec<i64>,
    pub times: Vec<f64>,
    /// Every step, one value per wheel: rail displacement, velocity, acceleration under it
    /// (NaN while off the track), m, m/s, m/s^2.
    pub wheel_u: Vec<f64>,
    pub wheel_v: Vec<f64>,
    pub wheel_a: Vec<f64>,
    /// Vehicle mode, every step, per wheel: the contact force, N (NaN off the track).
    pub contact: Vec<f64>,
    /// Every step: rail, sleeper, ballast at mid-track.
    pub mid_u: Vec<f64>,
    pub mid_v: Vec<f64>,
    pub mid_a: Vec<f64>,
    /// Every step, per probe: u (m), M (N m), V right (N), rail seat, sleeper-ballast and
    /// ballast-subgrade force (N).
    pub probes: Vec<f64>,
    /// Spatial frames: step and time.
    pub frame_steps: Vec<i64>,
    pub frame_times: Vec<f64>,
    /// Per spatial frame: the rail deflection at every node, then the sleepers', then the
    /// ballast masses' (m, down positive).
    pub track_w: Vec<f64>,
    /// Per spatial frame: every wheel.
    pub frame_wheels: Vec<WheelSample>,
    /// Vehicle mode, per spatial frame: the DOFs of every car, and each car body's position.
    pub vehicle_q: Vec<f64>,
    pub car_x: Vec<f64>,
    /// Spatial frames that carry the design fields: their index among the block's frames.
    pub design_frames: Vec<usize>,
    /// Per design frame: the envelope's largest and smallest rail displacement at every
    /// node (m), of the moment (N m), and the moment now (N m), node by node, in that order.
    pub design_fields: Vec<f64>,
    /// Per design frame, per wheel: the moment under it, N m (`None` when the frame has none
    /// for that wheel).
    pub wheel_moments: Vec<Option<f64>>,
}

impl RawBlock {
    /// Bytes of samples held (what [`BLOCK_BYTES`] bounds).
    pub fn bytes(&self) -> usize {
        use std::mem::size_of;
        let f = size_of::<f64>();
        (self.steps.len() + self.frame_steps.len()) * 2 * f
            + (self.wheel_u.len() * 3
                + self.contact.len()
                + self.mid_u.len() * 3
                + self.probes.len()
                + self.track_w.len()
                + self.vehicle_q.len()
                + self.car_x.len()
                + self.design_fields.len())
                * f
            + self.frame_wheels.len() * size_of::<WheelSample>()
            + self.wheel_moments.len() * size_of::<Option<f64>>()
            + self.design_frames.len() * size_of::<usize>()
    }

    /// Whether it holds no step.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// Whether it should be handed over in a run of `planned` steps ([`block_steps`]).
    pub fn is_full(&self, planned: u64) -> bool {
        let Some(&first) = self.steps.first() else {
            return false;
        };
        let first = u64::try_from(first).unwrap_or(0);
        self.steps.len() >= block_steps(first, planned) || self.bytes() >= BLOCK_BYTES
    }
}

/// Copies frames into raw blocks.
pub struct Capture {
    /// Spatial state every this many steps, and at the last planned one.
    pub every: u64,
    pub planned_steps: u64,
    /// What each step and frame holds (the block shape's content): in vehicle mode the
    /// contact forces and the bodies are copied too.
    pub content: BlockContent,
    pub block: RawBlock,
}

impl Capture {
    /// Copy what the recording needs of `f`.
    pub fn push(&mut self, f: &Frame) {
        let b = &mut self.block;
        b.steps.push(f.step as i64);
        b.times.push(f.time);
        for w in f.wheels {
            let (u, v, a) = if w.on_track {
                (w.rail.u, w.rail.v, w.rail.a)
            } else {
                (f64::NAN, f64::NAN, f64::NAN)
            };
            b.wheel_u.push(u);
            b.wheel_v.push(v);
            b.wheel_a.push(a);
        }
        if self.content.vehicle() {
            b.contact.extend(
                f.wheels
                    .iter()
                    .map(|w| if w.on_track { w.force } else { f64::NAN }),
            );
        }
        for k in &f.midspan {
            b.mid_u.push(k.u);
            b.mid_v.push(k.v);
            b.mid_a.push(k.a);
        }
        for p in f.design.probes {
            b.probes.extend([
                p.rail.u,
                p.section.moment_n_m,
                p.section.shear_right_n,
                p.rail_seat_n,
                p.ballast_n,
                p.subgrade_n,
            ]);
        }
        if f.step.is_multiple_of(self.every) || f.step == self.planned_steps {
            self.push_spatial(f);
        }
    }

    fn push_spatial(&mut self, f: &Frame) {
        let b = &mut self.block;
        let (nodes, ns) = (self.content.nodes, self.content.sleepers);
        b.frame_steps.push(f.step as i64);
        b.frame_times.push(f.time);
        // The state layout of `TrackLayout`: rail (w, theta) per node, sleepers, ballast.
        b.track_w.extend(f.u.iter().step_by(2).take(nodes));
        b.track_w
            .extend_from_slice(&f.u[2 * nodes..2 * nodes + 2 * ns]);
        b.frame_wheels.extend_from_slice(f.wheels);
        if let (true, Some(view)) = (self.content.vehicle(), f.vehicle) {
            b.vehicle_q.extend_from_slice(view.q);
            b.car_x.extend_from_slice(view.car_x);
        }
        let d = &f.design;
        // The fields along the whole track are current only at whole-track steps.
        if d.field(Field::Moment).len() == nodes && d.whole_track {
            b.design_frames.push(b.frame_steps.len() - 1);
            let e = d.envelopes;
            for vals in [
                e.max(Field::Displacement),
                e.min(Field::Displacement),
                e.max(Field::Moment),
                e.min(Field::Moment),
                d.field(Field::Moment),
            ] {
                b.design_fields.extend_from_slice(vals);
            }
            b.wheel_moments
                .extend((0..f.wheels.len()).map(|i| d.wheels.get(i).map(|s| s.moment_n_m)));
        }
    }

    /// Whether the block should be handed over.
    pub fn block_full(&self) -> bool {
        self.block.is_full(self.planned_steps)
    }

    /// The block so far, leaving an empty one (with `spare`'s capacity, when given).
    pub fn take(&mut self, spare: Option<RawBlock>) -> RawBlock {
        let next = spare.unwrap_or_default();
        std::mem::replace(&mut self.block, next)
    }
}

/// The greatest common divisor of `a` and `b` (Euclid).
fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Empty `v`; when it has no room for `n` values, give it that room and write it once, so
/// that its memory is mapped by the thread that prepares it, not by the time loop.
fn ready<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) {
    v.clear();
    if v.capacity() < n {
        *v = Vec::with_capacity(n);
        v.resize(n, fill);
        v.clear();
    }
}

impl RawBlock {
    /// Empty every vector, each with room for a full block of `shape` (a block handed back
    /// for reuse, or a new one made ready by the writer thread): the time loop then fills it
    /// without growing a vector or touching a page for the first time.
    pub fn prepare(&mut self, shape: &BlockShape) {
        let c = &shape.content;
        let (n, fr, df, nw) = (shape.steps, shape.frames, shape.design_frames, c.wheels);
        let vehicle = usize::from(c.vehicle());
        ready(&mut self.steps, n, 0);
        ready(&mut self.frame_steps, fr, 0);
        ready(&mut self.design_frames, df, 0);
        ready(&mut self.frame_wheels, fr * nw, WheelSample::off_track(0.0));
        ready(&mut self.wheel_moments, df * nw, None);
        for (v, len) in [
            (&mut self.times, n),
            (&mut self.wheel_u, n * nw),
            (&mut self.wheel_v, n * nw),
            (&mut self.wheel_a, n * nw),
            (&mut self.contact, vehicle * n * nw),
            (&mut self.mid_u, 3 * n),
            (&mut self.mid_v, 3 * n),
            (&mut self.mid_a, 3 * n),
            (&mut self.probes, 6 * n * c.probes),
            (&mut self.frame_times, fr),
            (&mut self.track_w, fr * (c.nodes + 2 * c.sleepers)),
            (
                &mut self.vehicle_q,
                fr * c.cars * crate::model::vehicle::dof::N,
            ),
            (&mut self.car_x, fr * c.cars),
            (&mut self.design_fields, df * 5 * c.nodes),
        ] {
            ready(v, len, 0.0);
        }
    }

    /// Empty every vector, keeping its capacity (a block sent back for reuse).
    pub fn clear(&mut self) {
        self.steps.clear();
        self.frame_steps.clear();
        self.design_frames.clear();
        self.frame_wheels.clear();
        self.wheel_moments.clear();
        for v in [
            &mut self.times,
            &mut self.wheel_u,
            &mut self.wheel_v,
            &mut self.wheel_a,
            &mut self.contact,
            &mut self.mid_u,
            &mut self.mid_v,
            &mut self.mid_a,
            &mut self.probes,
            &mut self.frame_times,
            &mut self.track_w,
            &mut self.vehicle_q,
            &mut self.car_x,
            &mut self.design_fields,
        ] {
            v.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocks a run of `planned` steps is handed over in: each step's row pushed into a
    /// raw block, handed over when [`RawBlock::is_full`] says so, the rest at the end.
    fn handed_over(planned: u64) -> Vec<usize> {
        let mut block = RawBlock::default();
        let mut sizes = Vec::new();
        for step in 0..=planned {
            block.steps.push(step as i64);
            if block.is_full(planned) {
                sizes.push(block.steps.len());
                block.clear();
            }
        }
        if !block.is_empty() {
            sizes.push(block.steps.len());
        }
        sizes
    }

    /// A block filled as the time loop fills it (`push`'s counts: per step the time, three
    /// values per wheel, the contact forces, nine mid-track values, six per probe; per frame
    /// every node, sleeper and ballast mass, the wheels and the cars; per design frame five
    /// fields along the rail and a moment per wheel) until it is full, in a run of
    /// `planned` steps. Returns whether every vector stayed within the room `prepare` gave
    /// it, and whether any reallocated.
    fn fill_prepared(shape: &BlockShape, every: u64, design_every: u64) -> (bool, bool) {
        let c = shape.content;
        let mut b = RawBlock::default();
        b.prepare(shape);
        let caps = |b: &RawBlock| {
            [
                b.steps.capacity(),
                b.times.capacity(),
                b.wheel_u.capacity(),
                b.contact.capacity(),
                b.mid_u.capacity(),
                b.probes.capacity(),
                b.frame_steps.capacity(),
                b.track_w.capacity(),
                b.frame_wheels.capacity(),
                b.vehicle_q.capacity(),
                b.car_x.capacity(),
                b.design_frames.capacity(),
                b.design_fields.capacity(),
                b.wheel_moments.capacity(),
            ]
        };
        let before = caps(&b);
        let planned = 1_000_000u64;
        // A block in the middle of the run (its first step a multiple of both intervals).
        let first = every * design_every * 1000;
        for step in first.. {
            b.steps.push(step as i64);
            b.times.push(0.0);
            for v in [&mut b.wheel_u, &mut b.wheel_v, &mut b.wheel_a] {
                v.extend(std::iter::repeat_n(0.0, c.wheels));
            }
            if c.vehicle() {
                b.contact.extend(std::iter::repeat_n(0.0, c.wheels));
            }
            for v in [&mut b.mid_u, &mut b.mid_v, &mut b.mid_a] {
                v.extend([0.0; 3]);
            }
            b.probes.extend(std::iter::repeat_n(0.0, 6 * c.probes));
            if step.is_multiple_of(every) {
                b.frame_steps.push(step as i64);
                b.frame_times.push(0.0);
                b.track_w
                    .extend(std::iter::repeat_n(0.0, c.nodes + 2 * c.sleepers));
                b.frame_wheels
                    .extend(std::iter::repeat_n(WheelSample::off_track(0.0), c.wheels));
                if c.vehicle() {
                    b.vehicle_q.extend(std::iter::repeat_n(
                        0.0,
                        crate::model::vehicle::dof::N * c.cars,
                    ));
                    b.car_x.extend(std::iter::repeat_n(0.0, c.cars));
                }
                if step.is_multiple_of(design_every) {
                    b.design_frames.push(b.frame_steps.len() - 1);
                    b.design_fields
                        .extend(std::iter::repeat_n(0.0, 5 * c.nodes));
                    b.wheel_moments.extend(std::iter::repeat_n(None, c.wheels));
                }
            }
            if b.is_full(planned) {
                break;
            }
        }
        let fits = b.steps.len() <= shape.steps
            && b.frame_steps.len() <= shape.frames
            && b.design_frames.len() <= shape.design_frames;
        (fits, caps(&b) != before)
    }

    /// The prepared room holds a full block whatever limits it first: the step count (the
    /// paper's sampling, a train, probes, design fields every frame or every fifth) or the
    /// byte limit (`--every-step`, a long track), so the time loop never grows a prepared
    /// vector.
    #[test]
    fn a_prepared_block_has_room_for_a_full_block() {
        let paper = BlockContent {
            wheels: 4,
            cars: 0,
            probes: 0,
            nodes: 168,
            sleepers: 166,
        };
        let train = BlockContent {
            wheels: 32,
            cars: 8,
            probes: 2,
            ..paper
        };
        let long = BlockContent {
            nodes: 33_401,
            sleepers: 8_350,
            ..paper
        };
        for (content, every, design_every) in [
            (paper, 20, 10),
            (paper, 1, 10),
            (paper, 20, 100),
            (train, 20, 10),
            (train, 1, 1),
            (long, 20, 10),
            (long, 1, 10),
        ] {
            let shape = BlockShape::new(content, every, design_every);
            let (fits, grew) = fill_prepared(&shape, every, design_every);
            assert!(
                fits && !grew,
                "{content:?} every {every}, {design_every}: {shape:?}"
            );
        }
        // The byte limit is what ends an every-step block of the paper, long before 8192.
        assert!(BlockShape::new(paper, 1, 10).steps < BLOCK_STEPS);
        assert_eq!(BlockShape::new(paper, 20, 10).steps, BLOCK_STEPS);
    }

    /// Every row lands in exactly one block; no block exceeds [`BLOCK_STEPS`]; the first
    /// and the last hold at most [`SMALL_BLOCK_STEPS`] and no other fewer (so the small
    /// blocks cost a handful of extra chunks, at most three more than
    /// `log2(BLOCK_STEPS / SMALL_BLOCK_STEPS)`); after the first, each block holds at most
    /// half the rows left at its start (or the minimum), so they shrink toward the end.
    #[test]
    fn blocks_tile_the_run_and_halve_toward_its_end() {
        for planned in [
            0u64, 1, 255, 256, 511, 1000, 8191, 8192, 16_383, 58_600, 100_000,
        ] {
            let sizes = handed_over(planned);
            assert_eq!(sizes.iter().sum::<usize>() as u64, planned + 1, "{planned}");
            assert!(
                sizes.iter().all(|&n| n <= BLOCK_STEPS),
                "{planned}: {sizes:?}"
            );
            let (&last, rest) = sizes.split_last().expect("one block at least");
            assert!(last <= SMALL_BLOCK_STEPS, "{planned}: {sizes:?}");
            assert!(sizes[0] <= SMALL_BLOCK_STEPS, "{planned}: {sizes:?}");
            assert!(rest
                .iter()
                .all(|&n| n >= SMALL_BLOCK_STEPS.min(planned as usize + 1)));
            let mut left = planned as usize + 1 - sizes[0];
            for &n in &sizes[1..] {
                assert!(
                    n <= left.div_ceil(2).max(SMALL_BLOCK_STEPS),
                    "{planned}: {sizes:?}"
                );
                left -= n;
            }
            let full = (planned as usize + 1) / BLOCK_STEPS;
            let small = (BLOCK_STEPS / SMALL_BLOCK_STEPS).ilog2() as usize + 3;
            assert!(sizes.len() <= full + small, "{planned}: {sizes:?}");
        }
    }
}
