//! The peak tracker: running maxima over every frame, reduced to the [`Summary`] at the end.

use std::collections::BTreeMap;

use super::design::DesignTracker;
use super::joints::JointTracker;
use crate::error::Result;
use crate::model::vehicle::dof;
use crate::model::CarInfo;
use crate::observe::design::Extreme;
use crate::observe::summary::{
    CarSummary, ContactEvent, Definitions, DofPeaks, HangingSummary, LayerPeaks, Midspan, Peaks,
    Program, RailTemperatureSummary, ScenarioId, Summary, TrackFacts, VehicleSummary, WheelPeaks,
    WHEEL_END_CLEARANCE_M,
};
use crate::observe::{ContactChange, Frame, Kinematics, Recorder, RunInfo, TrackLayout};

impl Peaks {
    /// Take `k` into the maxima of |u|, |v|, |a|.
    pub(crate) fn observe(&mut self, k: &Kinematics) {
        self.displacement_m = self.displacement_m.max(k.u.abs());
        self.velocity_m_per_s = self.velocity_m_per_s.max(k.v.abs());
        self.acceleration_m_per_s2 = self.acceleration_m_per_s2.max(k.a.abs());
    }
}

/// Running maxima, updated every frame, reduced into a [`Summary`] at the end. An observer
/// like the others: it learns everything from `start` and `frame` (contact changes, gap
/// forces and solver counters arrive in the frame).
#[derive(Debug, Clone, Default)]
pub struct PeakTracker {
    run: Option<Tracking>,
}

/// What is tracked once the run has started.
#[derive(Debug, Clone)]
struct Tracking {
    /// The summary's fixed part (identity, run and track facts), filled at the start.
    head: Summary,
    /// Rail and sleeper DOF counts, to take the layers' peaks.
    layout: (usize, usize),
    /// Each layer's largest |u|, |v|, |a| so far.
    layers: LayerPeaks,
    midspan: [Peaks; 3],
    midspan_x: f64,
    by_nearest: Vec<[Peaks; 3]>,
    wheels: Vec<WheelPeaks>,
    window: (f64, f64),
    /// Step of the last frame seen.
    last_step: u64,
    vehicle: Option<VehicleSummary>,
    /// Vehicle DOF extremes in DOF order (the summary's map is built from them at the end).
    vehicle_dofs: Vec<DofPeaks>,
    hanging: Vec<HangingSummary>,
    joints: Vec<JointTracker>,
    /// The cars of a train from the catalogue or `[[train.cars]]`.
    cars: Vec<CarInfo>,
    design: DesignTracker,
}

impl PeakTracker {
    /// A tracker; it learns the run at [`Recorder::start`].
    pub fn new() -> PeakTracker {
        PeakTracker::default()
    }

    /// The summary of the run so far: steps done and completeness from the last frame.
    ///
    /// # Panics
    /// If called before `start` (a programming error).
    pub fn summary(&self) -> Summary {
        self.run
            .as_ref()
            .expect("the peak tracker is started before it is asked")
            .summary()
    }

    /// The largest value of each design quantity so far, where and when: the static
    /// companions are computed for them. Empty before `start`.
    pub fn design_maxima(&self) -> Vec<(crate::observe::design::DesignQuantity, Extreme)> {
        self.run
            .as_ref()
            .map_or_else(Vec::new, |t| t.design.maxima())
    }
}

impl Recorder for PeakTracker {
    fn start(&mut self, info: &RunInfo) -> Result<()> {
        self.run = Some(Tracking::new(info));
        Ok(())
    }

    fn frame(&mut self, frame: &Frame) -> Result<()> {
        if let Some(t) = self.run.as_mut() {
            t.observe(frame);
        }
        Ok(())
    }

    fn finish(&mut self, _summary: &Summary) -> Result<()> {
        Ok(())
    }
}

/// The summary's fixed part: everything known before the first step.
fn head(info: &RunInfo) -> Summary {
    let sc = info.scenario;
    let j = info.midspan_sleeper;
    Summary {
        program: Program::this(),
        scenario: ScenarioId {
            name: sc.name.clone(),
            file: sc.source.file.clone(),
            overrides: sc.source.overrides.clone(),
        },
        complete: false,
        axial_force_n: sc.axial_force(),
        speed_m_per_s: sc.loading.speed(),
        time_step_s: info.dt,
        steps: 0,
        planned_steps: info.steps,
        duration_s: 0.0,
        method: sc.solver.method.label(),
        track: TrackFacts {
            length_m: sc.track.length(),
            sleepers: sc.track.sleepers(),
            dofs: info.layout.free_dofs,
            buckling_force_n: info.buckling_force_n,
            buckling_force_continuous_n: sc.track.continuous_buckling_force(),
        },
        peaks: LayerPeaks::default(),
        midspan: Midspan {
            sleeper_index: j,
            x_m: sc.track.sleeper_x(j),
            ..Default::default()
        },
        wheels: Vec::new(),
        cars: Vec::new(),
        vehicle: None,
        hanging: Vec::new(),
        joints: Vec::new(),
        envelopes: Default::default(),
        probes: Vec::new(),
        rail_temperature: sc.track.rail.temperature.map(|t| {
            let (e, a) = (
                sc.track.rail.youngs_modulus.value(),
                sc.track.rail.area.value(),
            );
            RailTemperatureSummary {
                change_k: t.change.value(),
                thermal_expansion_per_k: t.expansion.value(),
                area_m2: a,
                axial_force_n: sc.axial_force(),
                force_per_kelvin_n: e * a * t.expansion.value(),
                share_of_buckling: sc.axial_force() / info.buckling_force_n,
            }
        }),
        warnings: info.warnings.to_vec(),
        definitions: Definitions::default(),
        stations: None,
    }
}

impl Tracking {
    fn new(info: &RunInfo) -> Tracking {
        let layout: &TrackLayout = info.layout;
        let len = layout.length_m();
        let track = &info.scenario.track;
        Tracking {
            head: head(info),
            layout: (layout.rail_dofs(), layout.sleepers()),
            layers: LayerPeaks::default(),
            midspan: [Peaks::default(); 3],
            midspan_x: track.sleeper_x(info.midspan_sleeper),
            by_nearest: vec![[Peaks::default(); 3]; info.wheel_offsets.len()],
            wheels: info
                .wheel_offsets
                .iter()
                .zip(&info.nominal_loads)
                .enumerate()
                .map(|(k, (&o, &l))| {
                    let cars = info.scenario.loading.cars();
                    let (car, car_wheel) = if cars.is_empty() {
                        (None, None)
                    } else {
                        let (c, j) = CarInfo::locate(cars, k);
                        (Some(c), Some(j))
                    };
                    WheelPeaks {
                        offset_m: o,
                        load_n: l,
                        car,
                        car_wheel,
                        ..Default::default()
                    }
                })
                .collect(),
            window: (WHEEL_END_CLEARANCE_M, len - WHEEL_END_CLEARANCE_M),
            last_step: 0,
            vehicle: info.vehicle.map(|v| VehicleSummary {
                preset: v.preset.clone(),
                contact_law: v.contact.label(),
                static_wheel_loads_n: v.static_wheel_loads(),
                dofs: Default::default(),
                loss_of_contact: Vec::new(),
                influence_solves: 0,
                contact_iterations_max: 0,
                irregularity_fade_in_m: v
                    .surface
                    .fade_in
                    .map(|f| [f.from(), f.from() + f.length()]),
            }),
            hanging: track
                .hanging
                .iter()
                .map(|h| HangingSummary {
                    sleeper: h.sleeper,
                    x_m: track.sleeper_x(h.sleeper),
                    gap_m: h.gap,
                    closed: false,
                    force_max_n: 0.0,
                    force_max_at_s: None,
                })
                .collect(),
            joints: info
                .joints
                .iter()
                .map(|j| JointTracker::new(info, j))
                .collect(),
            design: DesignTracker::new(info),
            cars: info.scenario.loading.cars().to_vec(),
            vehicle_dofs: if let Some(v) = info.vehicle {
                (0..v.cars.len())
                    .flat_map(|_| dof::NAMES.iter())
                    .map(|n| DofPeaks {
                        unit: if n.ends_with("pitch") { "rad" } else { "m" }.into(),
                        displacement_min: f64::INFINITY,
                        displacement_max: f64::NEG_INFINITY,
                        acceleration_max_abs: 0.0,
                    })
                    .collect()
            } else {
                Vec::new()
            },
        }
    }

    /// Take the contact changes of a frame.
    fn contact_changes(&mut self, changes: &[ContactChange], t: f64) {
        let Some(v) = self.vehicle.as_mut() else {
            return;
        };
        for c in changes {
            match *c {
                ContactChange::Lost { wheel, x_m } => v.loss_of_contact.push(ContactEvent {
                    wheel,
                    lost_at_s: t,
                    lost_at_x_m: x_m,
                    regained_at_s: None,
                }),
                ContactChange::Regained { wheel } => {
                    if let Some(e) = v
                        .loss_of_contact
                        .iter_mut()
                        .rev()
                        .find(|e| e.wheel == wheel && e.regained_at_s.is_none())
                    {
                        e.regained_at_s = Some(t);
                    }
                }
            }
        }
    }

    /// Take the forces across the hanging sleepers' gaps (N, in `track.hanging` order) at
    /// time `t`.
    fn gap_forces(&mut self, forces: &[f64], t: f64) {
        for (h, &f) in self.hanging.iter_mut().zip(forces) {
            if f > 0.0 {
                h.closed = true;
                if f > h.force_max_n {
                    h.force_max_n = f;
                    h.force_max_at_s = Some(t);
                }
            }
        }
    }

    /// Take one frame into the maxima.
    fn observe(&mut self, f: &Frame) {
        self.last_step = f.step;
        self.contact_changes(f.contact_changes, f.time);
        self.gap_forces(f.gap_forces, f.time);
        if let Some(v) = self.vehicle.as_mut() {
            v.influence_solves = f.solver.influence_solves;
            v.contact_iterations_max = v.contact_iterations_max.max(f.solver.contact_iterations);
        }
        self.observe_layers(f);
        for (p, k) in self.midspan.iter_mut().zip(&f.midspan) {
            p.observe(k);
        }
        let nearest = f
            .wheels
            .iter()
            .enumerate()
            .filter(|(_, w)| w.on_track)
            .min_by(|a, b| {
                (a.1.x - self.midspan_x)
                    .abs()
                    .total_cmp(&(b.1.x - self.midspan_x).abs())
            })
            .map(|(k, _)| k);
        if let Some(k) = nearest {
            for (p, m) in self.by_nearest[k].iter_mut().zip(&f.midspan) {
                p.observe(m);
            }
        }
        if let Some(vf) = f.vehicle.as_ref() {
            for (i, p) in self.vehicle_dofs.iter_mut().enumerate() {
                p.displacement_min = p.displacement_min.min(vf.q[i]);
                p.displacement_max = p.displacement_max.max(vf.q[i]);
                p.acceleration_max_abs = p.acceleration_max_abs.max(vf.a[i].abs());
            }
        }
        for j in &mut self.joints {
            j.observe(f.wheels);
        }
        self.design.observe(&f.design, f.wheels, f.time);
        let (lo, hi) = self.window;
        for (p, w) in self.wheels.iter_mut().zip(f.wheels) {
            if !w.on_track {
                continue;
            }
            if p.contact_force_max_n.is_none_or(|m| w.force > m) {
                p.contact_force_max_n = Some(w.force);
                p.contact_force_max_at_x_m = Some(w.x);
            }
            let fmin = p.contact_force_min_n.map_or(w.force, |m| m.min(w.force));
            p.contact_force_min_n = Some(fmin);
            if w.x >= lo && w.x <= hi {
                let upd = |o: Option<f64>, x: f64| Some(o.map_or(x.abs(), |m: f64| m.max(x.abs())));
                p.rail_displacement_m = upd(p.rail_displacement_m, w.rail.u);
                p.rail_velocity_m_per_s = upd(p.rail_velocity_m_per_s, w.rail.v);
                p.rail_acceleration_m_per_s2 = upd(p.rail_acceleration_m_per_s2, w.rail.a);
            }
        }
    }

    /// The layers' largest |u|, |v|, |a| in this frame taken into the running peaks: the
    /// rail's displacement DOFs (every other rail DOF), the sleepers', the ballast masses'.
    fn observe_layers(&mut self, f: &Frame) {
        let (nr, ns) = self.layout;
        let l = &mut self.layers;
        for (x, peak) in [
            (
                f.u,
                [
                    &mut l.rail.displacement_m,
                    &mut l.sleeper.displacement_m,
                    &mut l.ballast.displacement_m,
                ],
            ),
            (
                f.v,
                [
                    &mut l.rail.velocity_m_per_s,
                    &mut l.sleeper.velocity_m_per_s,
                    &mut l.ballast.velocity_m_per_s,
                ],
            ),
            (
                f.a,
                [
                    &mut l.rail.acceleration_m_per_s2,
                    &mut l.sleeper.acceleration_m_per_s2,
                    &mut l.ballast.acceleration_m_per_s2,
                ],
            ),
        ] {
            let [rail, sleeper, ballast] = peak;
            for (p, now) in [
                (rail, largest_abs_even(&x[..nr])),
                (sleeper, largest_abs(&x[nr..nr + ns])),
                (ballast, largest_abs(&x[nr + ns..nr + 2 * ns])),
            ] {
                *p = larger(*p, now);
            }
        }
    }

    /// The layers' peaks so far.
    fn layer_peaks(&self) -> LayerPeaks {
        self.layers
    }

    fn summary(&self) -> Summary {
        let mut s = self.head.clone();
        let dt = s.time_step_s;
        s.steps = self.last_step;
        s.complete = self.last_step == s.planned_steps;
        s.duration_s = self.last_step as f64 * dt;
        s.peaks = self.layer_peaks();
        s.midspan.rail = self.midspan[0];
        s.midspan.sleeper = self.midspan[1];
        s.midspan.ballast = self.midspan[2];
        s.midspan.by_nearest_wheel = self
            .by_nearest
            .iter()
            .map(|p| LayerPeaks {
                rail: p[0],
                sleeper: p[1],
                ballast: p[2],
            })
            .collect();
        s.wheels = self.wheels.clone();
        let per_car = |c: usize| -> BTreeMap<String, DofPeaks> {
            match self.vehicle_dofs.get(c * dof::N..(c + 1) * dof::N) {
                Some(d) => dof::NAMES
                    .iter()
                    .map(|n| n.to_string())
                    .zip(d.iter().cloned())
                    .collect(),
                None => BTreeMap::new(),
            }
        };
        s.cars = self
            .cars
            .iter()
            .enumerate()
            .map(|(c, info)| CarSummary {
                car: c,
                preset: info.preset.clone(),
                wheels: [info.first_wheel, info.first_wheel + info.wheels - 1],
                offset_m: info.offset_m,
                length_m: info.length_m,
                static_wheel_loads_n: info.static_wheel_loads_n.clone(),
                dofs: per_car(c),
            })
            .collect();
        s.vehicle = self.vehicle.clone().map(|mut v| {
            v.dofs = per_car(0);
            v
        });
        s.hanging = self.hanging.clone();
        s.joints = self.joints.iter().map(|j| j.summary(dt)).collect();
        s.envelopes = self.design.envelopes();
        s.probes = self.design.probes();
        s
    }
}

/// The larger of two magnitudes, as a compare-and-select (NaN never reaches here: the
/// stepper stops on a non-finite state). Magnitudes have no signed zeros, so the largest of
/// a set is the same number in any order of comparison.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// `max |x_i|` (0 for none), over four independent running maxima so that the compares do
/// not wait for each other.
fn largest_abs(x: &[f64]) -> f64 {
    let mut m = [0.0f64; 4];
    let (chunks, rest) = x.as_chunks::<4>();
    for c in chunks {
        for k in 0..4 {
            m[k] = larger(m[k], c[k].abs());
        }
    }
    for v in rest {
        m[0] = larger(m[0], v.abs());
    }
    larger(larger(m[0], m[1]), larger(m[2], m[3]))
}

/// `max |x_i|` over the even entries `x_0, x_2, ...` (the rail's displacements among its
/// interleaved displacements and rotations; `x` has even length).
fn largest_abs_even(x: &[f64]) -> f64 {
    let mut m = [0.0f64; 2];
    let (chunks, rest) = x.as_chunks::<4>();
    for c in chunks {
        m[0] = larger(m[0], c[0].abs());
        m[1] = larger(m[1], c[2].abs());
    }
    if let Some(v) = rest.first() {
        m[0] = larger(m[0], v.abs());
    }
    larger(m[0], m[1])
}

#[cfg(test)]
mod tests {
    use super::{largest_abs, largest_abs_even};

    /// The unrolled maxima against a plain fold, for every length from 0 to 13 (the
    /// unrolled loops' remainders), with the largest magnitude in every position, negative
    /// and positive, and with negative zeros: the same number, bit for bit.
    #[test]
    fn largest_magnitudes_are_those_of_a_plain_fold() {
        for n in 0..14 {
            for peak in 0..n.max(1) {
                for sign in [1.0, -1.0] {
                    let x: Vec<f64> = (0..n)
                        .map(|i| {
                            if i == peak {
                                sign * 7.5
                            } else if i % 3 == 0 {
                                -0.0
                            } else {
                                (i as f64 * 0.9).sin()
                            }
                        })
                        .collect();
                    let fold = |it: &mut dyn Iterator<Item = &f64>| {
                        it.fold(0.0f64, |a, &b| a.max(b.abs()))
                    };
                    let all = fold(&mut x.iter());
                    assert_eq!(largest_abs(&x).to_bits(), all.to_bits(), "{x:?}");
                    if n % 2 == 0 {
                        let even = fold(&mut x.iter().step_by(2));
                        assert_eq!(largest_abs_even(&x).to_bits(), even.to_bits(), "{x:?}");
                    }
                }
            }
        }
    }
}
