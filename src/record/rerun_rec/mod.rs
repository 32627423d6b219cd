//! The Rerun recorder: every run as a `.rrd` file for the Rerun Viewer (`rerun = "=0.36.3"`;
//! the viewer must be the same version, `pip install rerun-sdk==0.36.3`).
//!
//! What goes where is listed in [`paths`] and in `docs/recording.md`. In short:
//! - timelines `time` (simulation time, a duration) and `step` (the integration step);
//! - the time series under `plots/` at every step, t = 0 included (steps + 1 samples);
//! - the spatial state (`world/`, `profile/`) every
//!   [`RecordSettings::every_steps`](crate::scenario::RecordSettings::every_steps) steps
//!   (`--every-step`: every step) and at the last step;
//! - static: the undeformed track and ground, sleeper positions, the scenario as run, the
//!   program version, the recording properties (`run` under the recording's properties), and
//!   the layout (blueprint).
//!
//! The time loop only copies: each frame's numbers go into a raw block of plain vectors
//! (`capture`), handed every [`BLOCK_STEPS`] steps (or [`BLOCK_BYTES`]; fewer toward the
//! planned end, [`block_steps`]) to the writer thread through a bounded channel (`sink`).
//! That thread turns blocks into columns, one chunk per entity and block (`blocks`), and
//! encodes, compresses and writes them: the recording's work runs beside the run, on a
//! second core when there is one, and memory stays bounded (a slow disk slows the run).
//!
//! The file is written through a handle the caller staged (a temporary file beside the
//! target, created exclusively; [`crate::output::Outputs`]), by the SDK's encoder in a writer
//! thread of our own (`sink`). [`Recorder::finish`] (also after an interruption, with the
//! property `complete` false) ends the stream, so the file has its footer; the caller then
//! commits it with the run's other outputs. A run that fails before `finish` or is killed
//! leaves the previous recording untouched.

//! Files: [`paths`] (entity paths), `colours`, `static_scene` (geometry, views and texts
//! logged once), `faults` (track faults drawn and labelled), `capture` (the copy in the time
//! loop), `blocks` (the columns of a block), `properties` (the recording's properties and the closing summary),
//! `layout` (the stored blueprint), [`scene`] (drawing geometry and magnification) and
//! [`sweep`] (the sweep's recording).

mod arrays;
mod blocks;
mod capture;
mod colours;
mod design;
mod faults;
mod layout;
pub mod paths;
mod properties;
pub mod receptance;
pub mod scene;
mod sink;
mod static_scene;
pub mod sweep;
mod title;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rerun::sink::LogSink;
use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::error::{Error, Result};
use crate::observe::{Frame, Recorder, RunInfo};
use crate::output::Outputs;
use crate::summary::Summary;
use blocks::Columns;
use capture::{BlockContent, BlockShape, Capture};
use scene::{Scene, VehicleScene};
use sink::{BlockSender, HandleSink};

pub use capture::{block_steps, BLOCK_BYTES, BLOCK_STEPS, SMALL_BLOCK_STEPS};
pub use layout::track_view_name;
pub use title::{kilonewtons, run_title};

/// Application id of every recording (a layout file must carry the same id to apply).
pub const APP_ID: &str = "trackdyn";

/// Most memory the recorder holds for a run of `sc`, bytes (with `every_step`, the spatial
/// state at every step). A raw block is handed over when it holds [`BLOCK_STEPS`]
/// steps or [`BLOCK_BYTES`] (so it holds at most that plus one step and one frame).
/// Blocks alive at once: the one being filled, those queued for the writer, the one it is
/// turning into columns and one handed back for reuse, each with up to twice its size in
/// capacity; plus the columns of one block, about as much again as its samples. A block's
/// samples: per step, the time and step, three rail values per wheel and the contact force
/// in vehicle mode, nine mid-track values, six per probe (8 bytes each); per spatial frame,
/// the rail at every node and the sleepers and ballast masses (8 bytes each), the five
/// design fields along the rail (8 bytes per node), per wheel its sample (48) and moment
/// (16), the cars' DOFs and positions (88 per car), and the frame's step and time.
pub fn buffer_bytes(sc: &crate::model::run::Scenario, every_step: bool) -> u64 {
    let t = &sc.track;
    let wheels = sc.loading.wheel_offsets().len() as u64;
    let vehicle = matches!(sc.loading, crate::model::Loading::Vehicle(_));
    let per_wheel = if vehicle { 32 } else { 24 };
    let per_step = wheels
        .saturating_mul(per_wheel)
        .saturating_add(88)
        .saturating_add((sc.probes.len() as u64).saturating_mul(48));
    let nodes = (t.bays as u64)
        .saturating_mul(t.elements_per_bay as u64)
        .saturating_add(1);
    let cars = if vehicle {
        sc.loading.cars().len() as u64
    } else {
        0
    };
    let per_frame = nodes
        .saturating_mul(48)
        .saturating_add((t.sleepers() as u64).saturating_mul(16))
        .saturating_add(wheels.saturating_mul(64))
        .saturating_add(cars.saturating_mul(88))
        .saturating_add(16);
    let every = if every_step {
        1
    } else {
        sc.record.every_steps(sc.solver.time_step)
    };
    let steps = capture::BLOCK_STEPS as u64;
    let frames = steps.div_ceil(every).saturating_add(1);
    let block = steps
        .saturating_mul(per_step)
        .saturating_add(frames.saturating_mul(per_frame))
        .min(
            (capture::BLOCK_BYTES as u64)
                .saturating_add(per_step)
                .saturating_add(per_frame),
        );
    let alive = sink::QUEUE as u64 + 3;
    block.saturating_mul(2 * alive + 1)
}

/// Writes the run as a Rerun recording, into a file handle the caller staged (see
/// [`crate::output::Outputs`]): the caller commits it after [`Recorder::finish`].
pub struct RerunRecorder {
    /// The handle until `start`.
    file: Option<File>,
    /// The output as the user named it (for messages).
    shown: PathBuf,
    every_step: bool,
    live: Option<Live>,
}

/// The open recording.
struct Live {
    /// The copy of each frame, filled in the time loop.
    capture: Capture,
    /// Where full blocks go: the writer thread.
    blocks: BlockSender,
    rec: RecordingStream,
    /// The writer's first error, if any.
    write_error: sink::FailureSlot,
    scene: Scene,
    /// Vehicle on a rough rail: the surface sampled for drawing, positions and `r`, m.
    surface: Option<(Vec<f64>, Vec<f64>)>,
    every: u64,
    wheels: usize,
    /// Vehicle mode: where each car's bodies are drawn.
    vehicle: Option<Vec<VehicleScene>>,
    /// A train of several cars: each car's name ("car 0 (velaro-e-end)"); empty for one
    /// car or hand-written loads, whose entities and series keep their single-car form.
    car_names: Vec<String>,
    /// Wheels per car in the series of a train of several cars.
    car_wheels: Vec<(usize, usize)>,
    /// The design quantities' envelopes, moment and probes.
    design: design::DesignRec,
}

impl Live {
    /// Hand the block so far to the writer (nothing when it is empty).
    fn send_block(&mut self) {
        if self.capture.block.is_empty() {
            return;
        }
        let block = self.capture.take(self.blocks.spare());
        self.blocks.send(block);
    }
}

impl RerunRecorder {
    /// A recorder writing into `file` (a staged output's handle), which the user knows as
    /// `shown`. With `every_step`, the spatial state is logged at every step instead of at
    /// the scenario's `record` sampling.
    pub fn new(file: File, shown: &Path, every_step: bool) -> RerunRecorder {
        RerunRecorder {
            file: Some(file),
            shown: shown.to_path_buf(),
            every_step,
            live: None,
        }
    }

    /// The output as the user named it.
    pub fn target(&self) -> &Path {
        &self.shown
    }

    fn err(&self, source: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> Error {
        Error::Recording {
            path: self.shown.clone(),
            source: source.into(),
        }
    }
}

impl Recorder for RerunRecorder {
    fn start(&mut self, info: &RunInfo) -> Result<()> {
        let file = self.file.take().ok_or_else(|| self.err("started twice"))?;
        let sc = info.scenario;
        let node_x = info.layout.node_x_m.clone();
        let sleeper_x = info.layout.sleeper_xs();
        // The first wheel is the one with the smallest offset (the leader, offset 0 when the
        // scenario lists it first as documented); the bowl view measures from it.
        let offsets = &info.wheel_offsets;
        let lead = (0..offsets.len())
            .min_by(|&a, &b| offsets[a].total_cmp(&offsets[b]))
            .unwrap_or(0);
        let train_length = offsets.iter().fold(0.0, |m: f64, &o| m.max(o))
            - offsets.get(lead).copied().unwrap_or(0.0);
        let mut scene = Scene::new(
            node_x,
            sleeper_x,
            sc.record.magnification,
            info.static_depth_m,
            train_length,
        );
        let surface = info
            .vehicle
            .filter(|v| !v.surface.is_smooth())
            .map(|v| scene::sample_surface(scene.length, |x| v.surface.at(x)));
        if let Some((_, r)) = &surface {
            scene = scene.with_surface(r.iter().fold(0.0f64, |m, x| m.max(x.abs())));
        }
        let every = if self.every_step {
            1
        } else {
            sc.record.every_steps(info.dt)
        };
        let content = BlockContent {
            wheels: info.wheel_offsets.len(),
            cars: info.vehicle.map_or(0, |v| v.cars.len()),
            probes: info.design.probes.len(),
            nodes: scene.node_x.len(),
            sleepers: scene.sleeper_x.len(),
        };
        let shape = BlockShape::new(content, every, sc.design.every);
        let (sink, blocks, write_error) =
            HandleSink::with_blocks(file, shape).map_err(|e| self.err(e))?;
        let rec = RecordingStreamBuilder::new(APP_ID)
            .recording_name(title::run_title(
                &sc.name,
                sc.axial_force(),
                sc.loading.speed(),
            ))
            .set_sinks(vec![Box::new(sink) as Box<dyn LogSink>])
            .map_err(|e| self.err(e))?;
        let cars = sc.loading.cars();
        let (car_names, car_wheels): (Vec<String>, Vec<(usize, usize)>) = if cars.len() > 1 {
            cars.iter()
                .enumerate()
                .map(|(k, c)| {
                    let name = match &c.preset {
                        Some(p) => format!("car {k} ({p})"),
                        None => format!("car {k}"),
                    };
                    (name, (c.first_wheel, c.wheels))
                })
                .unzip()
        } else {
            (Vec::new(), Vec::new())
        };
        // What the following view tracks, and where it is at t = 0: the leading car's body
        // with a vehicle, the wheels (the train's middle) for moving loads.
        let first_body = if cars.len() > 1 {
            paths::car_body(0)
        } else {
            paths::CAR_BODY.to_string()
        };
        let tracked = match &sc.loading {
            crate::model::Loading::MovingLoads(m) => {
                (paths::WHEELS, m.start.value() - 0.5 * train_length)
            }
            crate::model::Loading::Vehicle(v) => (first_body.as_str(), v.car_centre(0, 0.0)),
        };
        let follow = cars.len() > 1 || scene.length > layout::FOLLOW_VIEW_TRACK_M;
        let design = design::DesignRec::new(info, &scene);
        layout::send(
            &rec,
            APP_ID,
            &scene,
            &layout::LayoutOptions {
                vehicle: info.vehicle.is_some(),
                car_names: &car_names,
                follow: follow.then_some(tracked),
                design: &layout::DesignViews {
                    moment: &design.scale,
                    probes: &info.design.probes,
                    stress: info.design.stress.is_some(),
                },
            },
        )
        .map_err(|e| self.err(e))?;
        let vehicle = info.vehicle.map(|v| {
            v.cars
                .iter()
                .map(|c| {
                    VehicleScene::new(
                        c.model.params.half_bogie_distance.value(),
                        c.model.params.half_wheelbase.value(),
                        scene.surface_magnification,
                    )
                })
                .collect()
        });
        let live = Live {
            capture: Capture {
                every,
                planned_steps: info.steps,
                content,
                block: Default::default(),
            },
            blocks,
            rec,
            write_error,
            scene,
            surface,
            every,
            wheels: info.wheel_offsets.len(),
            vehicle,
            car_names,
            car_wheels,
            design,
        };
        live.log_static(info).map_err(|e| self.err(e))?;
        // The stream's own messages (the recording's identity first) are with the writer
        // before the first block.
        live.rec.flush_blocking().map_err(|e| self.err(e))?;
        let store = live
            .rec
            .store_info()
            .map(|i| i.store_id)
            .ok_or_else(|| self.err("the recording stream has no store"))?;
        live.blocks.set_columns(
            Columns::new(
                live.scene.clone(),
                live.wheels,
                lead,
                live.vehicle.clone(),
                live.car_wheels.clone(),
                live.design.clone(),
            ),
            store,
        );
        self.live = Some(live);
        Ok(())
    }

    fn frame(&mut self, f: &Frame) -> Result<()> {
        let Some(live) = self.live.as_mut() else {
            return Ok(());
        };
        live.capture.push(f);
        if live.capture.block_full() {
            live.send_block();
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<()> {
        let Some(mut live) = self.live.take() else {
            return Ok(());
        };
        live.send_block();
        let result = live
            .log_end(summary)
            .map_err(|e| self.err(e))
            .and_then(|()| live.rec.flush_blocking().map_err(|e| self.err(e)));
        let write_error = Arc::clone(&live.write_error);
        // Dropping the last handle of the stream waits for the writer and writes the footer.
        drop(live);
        result?;
        let failed = write_error.lock().unwrap_or_else(|p| p.into_inner()).take();
        match failed {
            Some(e) => Err(self.err(e)),
            None => Ok(()),
        }
    }
}

/// A recording that is its command's only output: staged when created, committed when
/// finished (a sweep's per-case recordings, benchmarks).
pub struct StandaloneRecording {
    outputs: Option<Outputs>,
    recorder: RerunRecorder,
}

impl StandaloneRecording {
    /// Stage `path` and record into it.
    pub fn create(path: &Path, every_step: bool) -> Result<StandaloneRecording> {
        let mut outputs = Outputs::new();
        let id = outputs.file(path)?;
        let recorder = RerunRecorder::new(outputs.writer(id)?, path, every_step);
        Ok(StandaloneRecording {
            outputs: Some(outputs),
            recorder,
        })
    }
}

impl Recorder for StandaloneRecording {
    fn start(&mut self, info: &RunInfo) -> Result<()> {
        self.recorder.start(info)
    }
    fn frame(&mut self, frame: &Frame) -> Result<()> {
        self.recorder.frame(frame)
    }
    fn finish(&mut self, summary: &Summary) -> Result<()> {
        self.recorder.finish(summary)?;
        match self.outputs.take() {
            Some(o) => o.commit(),
            None => Ok(()),
        }
    }
}

type RrResult<T = ()> = std::result::Result<T, Box<dyn std::error::Error + Send + Sync>>;
