//! The P2 force at a dipped rail joint: Jenkins et al.'s closed-form estimate, with the
//! track's equivalent mass, stiffness and damping taken from the track as modelled.
//!
//! Jenkins, Stephenson, Clayton, Morland & Lyon, *The effect of track and vehicle
//! parameters on wheel/rail vertical dynamic forces*, Railway Engineering Journal 3 (1974):
//!
//! `P2 = P0 + 2 alpha v sqrt(Mu / (Mu + Mt)) [1 - pi Ct / (4 sqrt(Kt (Mu + Mt)))] sqrt(Kt Mu)`
//!
//! with `2 alpha` the total joint angle (rad), `v` the speed, `Mu` the unsprung mass per
//! wheel and `Mt, Kt, Ct` the equivalent track mass, stiffness and damping per wheel.
//!
//! **Where it comes from** (the lumped model the formula solves): at the joint the wheel's
//! vertical velocity relative to the rail turns by `2 alpha v`. In the short P1 phase the
//! wheel and the track mass share momentum, leaving both moving down at
//! `V0 = 2 alpha v Mu / (Mu + Mt)`; together they then vibrate on `Kt, Ct` at
//! `w2 = sqrt(Kt / (Mu + Mt))`. The formula is the peak track spring force `Kt V0 / w2`,
//! reduced by the damping to first order in `zeta = Ct / (2 sqrt(Kt (Mu + Mt)))`
//! (the factor `1 - pi zeta / 2`).
//!
//! The same lumped model, solved exactly ([`LumpedJoint`]), shows what the formula
//! approximates: the **contact** force is `Mu / (Mu + Mt)` of the spring and damper force
//! (the rest accelerates the track mass), and the damping acts exactly, not to first order.
//!
//! **Equivalent parameters** ([`EquivalentTrack::at_wheel`]): the single mass-spring-dashpot
//! whose dynamic stiffness `Kt - w^2 Mt + i w Ct` equals the track's, `1 / receptance`, in
//! value and in slope with respect to `w^2` at the coupled frequency `w2`, where the wheel
//! mass on the track resonates: `Re D(w2) = Mu w2^2`. This matches the residue of the
//! coupled system's P2 pole, which is what sets the P2 amplitude; it is not a fit to any
//! time history.

use crate::fem::assembly::TrackSystem;
use crate::solver::effective::FactorError;
use crate::solver::harmonic::{point_receptance, C64};
use crate::units::{Damping, Force, Mass, Stiffness, Q};

/// Why the equivalent track cannot be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquivalentError {
    /// The position is off the rail.
    #[error("x = {0} m is off the rail")]
    OffRail(f64),
    /// The harmonic solve failed.
    #[error(transparent)]
    Factor(#[from] FactorError),
    /// No frequency below the search limit satisfies `Re D(w) = Mu w^2`.
    #[error("no wheel-on-track resonance below {0:.0} Hz")]
    NoResonance(f64),
}

/// The track at one point as a single mass-spring-dashpot near one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquivalentTrack {
    /// Equivalent track mass `Mt`, kg.
    pub mass: Mass,
    /// Equivalent track stiffness `Kt`, N/m.
    pub stiffness: Stiffness,
    /// Equivalent track damping `Ct`, N s/m.
    pub damping: Damping,
    /// The frequency it is matched at, `w2 / 2 pi`, Hz.
    pub frequency_hz: f64,
}

/// Upper end of the search for the wheel-on-track resonance, Hz.
pub const MAX_RESONANCE_HZ: f64 = 1000.0;

impl EquivalentTrack {
    /// The equivalent track under a wheel of unsprung mass `unsprung` at `x` (m), with a
    /// contact spring `contact` (N/m) in series with the track (`None`: rigid contact, as in
    /// Jenkins's P2 model).
    pub fn at_wheel(
        sys: &TrackSystem,
        x: f64,
        unsprung: Mass,
        contact: Option<Stiffness>,
    ) -> Result<EquivalentTrack, EquivalentError> {
        let mu = unsprung.value();
        let dynamic_stiffness = |w: f64| -> Result<C64, EquivalentError> {
            let r = point_receptance(sys, x, w).ok_or(EquivalentError::OffRail(x))??;
            let r = r + contact.map_or(0.0, |k| 1.0 / k.value());
            Ok(1.0 / r)
        };
        // Re D(w) - Mu w^2 is positive at w = 0 (the static stiffness) and changes sign at
        // the resonance: bracket on a geometric grid, then bisect.
        let excess = |w: f64| dynamic_stiffness(w).map(|d| d.re - mu * w * w);
        let (mut lo, mut hi) = (std::f64::consts::TAU, 0.0);
        let max_w = std::f64::consts::TAU * MAX_RESONANCE_HZ;
        while excess(lo)? <= 0.0 {
            lo *= 0.5;
            if lo < 1e-3 {
                return Err(EquivalentError::NoResonance(MAX_RESONANCE_HZ));
            }
        }
        let mut w = lo;
        while hi == 0.0 {
            let next = w * 1.02;
            if next > max_w {
                return Err(EquivalentError::NoResonance(MAX_RESONANCE_HZ));
            }
            if excess(next)? <= 0.0 {
                lo = w;
                hi = next;
            }
            w = next;
        }
        while hi - lo > 1e-12 * hi {
            let mid = 0.5 * (lo + hi);
            if excess(mid)? > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let w2 = 0.5 * (lo + hi);
        // Slope of Re D in w^2 by a central difference (relative step 1e-4: the curvature
        // error is O(1e-8), the round-off O(1e-12 / 1e-8)).
        let h = 1e-4;
        let (wa, wb) = (w2 * (1.0 - h), w2 * (1.0 + h));
        let slope = (dynamic_stiffness(wb)?.re - dynamic_stiffness(wa)?.re) / (wb * wb - wa * wa);
        let d = dynamic_stiffness(w2)?;
        let mt = -slope;
        Ok(EquivalentTrack {
            mass: Q::si(mt),
            stiffness: Q::si(d.re + w2 * w2 * mt),
            damping: Q::si(d.im / w2),
            frequency_hz: w2 / std::f64::consts::TAU,
        })
    }

    /// Damping ratio of the wheel on this track, `Ct / (2 sqrt(Kt (Mu + Mt)))`.
    pub fn damping_ratio(&self, unsprung: Mass) -> f64 {
        self.damping.value()
            / (2.0 * (self.stiffness.value() * (unsprung.value() + self.mass.value())).sqrt())
    }
}

/// A wheel crossing a dipped joint: the data of the Jenkins estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointCrossing {
    /// Static wheel load `P0`, N.
    pub static_load: Force,
    /// Total joint angle `2 alpha`, rad.
    pub total_angle: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Unsprung mass per wheel `Mu`, kg.
    pub unsprung: Mass,
}

impl JointCrossing {
    /// Jenkins et al.'s P2, N (the static load included).
    pub fn jenkins_p2(&self, t: &EquivalentTrack) -> f64 {
        let (mu, mt, kt, ct) = (
            self.unsprung.value(),
            t.mass.value(),
            t.stiffness.value(),
            t.damping.value(),
        );
        let m = mu + mt;
        self.static_load.value()
            + self.total_angle
                * self.speed
                * (mu / m).sqrt()
                * (1.0 - std::f64::consts::PI * ct / (4.0 * (kt * m).sqrt()))
                * (kt * mu).sqrt()
    }

    /// The lumped model Jenkins's formula approximates, solved exactly.
    pub fn lumped(&self, t: &EquivalentTrack) -> LumpedJoint {
        let (mu, mt) = (self.unsprung.value(), t.mass.value());
        LumpedJoint {
            unsprung: mu,
            track_mass: mt,
            stiffness: t.stiffness.value(),
            damping: t.damping.value(),
            initial_velocity: self.total_angle * self.speed * mu / (mu + mt),
            static_load: self.static_load.value(),
        }
    }
}

/// The wheel and the equivalent track mass moving together on `Kt, Ct` after the P1 phase,
/// from the velocity `V0` the momentum exchange leaves: `z(t) = V0 / wd e^(-zeta wn t)
/// sin(wd t)`, downward. SI units throughout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedJoint {
    /// `Mu`, kg.
    pub unsprung: f64,
    /// `Mt`, kg.
    pub track_mass: f64,
    /// `Kt`, N/m.
    pub stiffness: f64,
    /// `Ct`, N s/m.
    pub damping: f64,
    /// `V0`, m/s.
    pub initial_velocity: f64,
    /// `P0`, N.
    pub static_load: f64,
}

impl LumpedJoint {
    /// Track displacement (m) and velocity (m/s), downward, at time `t` (s) after the joint.
    pub fn motion(&self, t: f64) -> (f64, f64) {
        let m = self.unsprung + self.track_mass;
        let wn = (self.stiffness / m).sqrt();
        let zeta = self.damping / (2.0 * (self.stiffness * m).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let e = (-zeta * wn * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let z = self.initial_velocity / wd * e * s;
        let v = self.initial_velocity * e * (c - zeta * wn / wd * s);
        (z, v)
    }

    /// The first maximum over the half period after the joint of `f(z, v)`, sampled at
    /// 20,000 points (relative error of a smooth maximum ~1e-9).
    fn first_peak(&self, f: impl Fn(f64, f64) -> f64) -> f64 {
        let m = self.unsprung + self.track_mass;
        let half_period = std::f64::consts::PI / (self.stiffness / m).sqrt();
        let n = 20_000;
        (0..=n)
            .map(|i| {
                let (z, v) = self.motion(half_period * i as f64 / n as f64);
                f(z, v)
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Peak track spring force `Kt z` plus `P0`, N: the quantity Jenkins's formula gives
    /// to first order in the damping ratio.
    pub fn spring_force_peak(&self) -> f64 {
        self.static_load + self.first_peak(|z, _| self.stiffness * z)
    }

    /// The wheel's share `Mu / (Mu + Mt)` of the track's spring and damper force: the
    /// rest accelerates the track mass.
    pub fn wheel_share(&self) -> f64 {
        self.unsprung / (self.unsprung + self.track_mass)
    }

    /// Wheel-rail contact force at time `t` (s) after the joint (P1 impulse excluded), N:
    /// `P0 + Mu / (Mu + Mt) (Kt z + Ct v)`.
    pub fn contact_force_at(&self, t: f64) -> f64 {
        let (z, v) = self.motion(t);
        self.static_load + self.wheel_share() * (self.stiffness * z + self.damping * v)
    }

    /// Peak wheel-rail contact force after the P1 phase, N.
    pub fn contact_force_peak(&self) -> f64 {
        self.static_load
            + self.wheel_share() * self.first_peak(|z, v| self.stiffness * z + self.damping * v)
    }

    /// Period of the P2 vibration, `2 pi / wd`, s.
    pub fn period(&self) -> f64 {
        let m = self.unsprung + self.track_mass;
        let wn = (self.stiffness / m).sqrt();
        let zeta = self.damping / (2.0 * (self.stiffness * m).sqrt());
        std::f64::consts::TAU / (wn * (1.0 - zeta * zeta).sqrt())
    }
}

/// The peak of a force history `f` (N, sampled every `dt` s from the joint) after a
/// centred moving average over `window` s, searched over centres in `[from, to]` s: the
/// average removes the P1 ringing (periods of a few ms) and leaves the P2 hump (tens of
/// ms) almost untouched. Returns `(time, value)`, or `None` when the largest value lies on
/// an end of the search interval (no interior peak: the interval is wrong for this signal).
pub fn smoothed_peak(f: &[f64], dt: f64, window: f64, from: f64, to: f64) -> Option<(f64, f64)> {
    let h = ((0.5 * window / dt).round() as usize).max(1);
    let n = 2 * h + 1;
    let first = ((from / dt).ceil() as usize).max(h);
    let last = ((to / dt).floor() as usize).min(f.len().checked_sub(h + 1)?);
    if last <= first + 1 {
        return None;
    }
    let mean = |i: usize| f[i - h..=i + h].iter().sum::<f64>() / n as f64;
    let (i, v) = (first..=last)
        .map(|i| (i, mean(i)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    (i != first && i != last).then_some((i as f64 * dt, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lumped(zeta: f64) -> LumpedJoint {
        let (mu, mt, kt) = (1000.0, 300.0, 100e6);
        LumpedJoint {
            unsprung: mu,
            track_mass: mt,
            stiffness: kt,
            damping: zeta * 2.0 * (kt * (mu + mt)).sqrt(),
            initial_velocity: 0.2 * mu / (mu + mt),
            static_load: 100e3,
        }
    }

    /// Undamped, the peak spring force is `Kt V0 / wn` exactly, and Jenkins's formula (for
    /// the same parameters) gives the same; damped, the exact peak
    /// `exp(-zeta / sqrt(1 - zeta^2) acos zeta)` differs from Jenkins's first-order factor
    /// `1 - pi zeta / 2` by `~2.23 zeta^2` (the next term of the expansion), bounded here by
    /// `3 zeta^2`.
    #[test]
    fn jenkins_is_the_lumped_model_to_first_order_in_damping() {
        for zeta in [0.0, 0.05, 0.1, 0.2] {
            let l = lumped(zeta);
            let eq = EquivalentTrack {
                mass: Q::si(l.track_mass),
                stiffness: Q::si(l.stiffness),
                damping: Q::si(l.damping),
                frequency_hz: 0.0,
            };
            let j = JointCrossing {
                static_load: Q::si(l.static_load),
                total_angle: 0.02,
                speed: 10.0,
                unsprung: Q::si(l.unsprung),
            };
            assert_eq!(j.lumped(&eq), l);
            let undamped = l.initial_velocity * (l.stiffness * (l.unsprung + l.track_mass)).sqrt();
            let exact = l.spring_force_peak() - l.static_load;
            let jenkins = j.jenkins_p2(&eq) - l.static_load;
            let closed = (-zeta / (1.0 - zeta * zeta).sqrt() * zeta.acos()).exp();
            assert!((exact / undamped - closed).abs() < 1e-8, "{zeta}");
            let err = (jenkins - exact) / undamped;
            assert!(err.abs() <= 3.0 * zeta * zeta + 1e-8, "{zeta}: {err}");
            if zeta > 0.0 {
                assert!(
                    err.abs() > 1.5 * zeta * zeta,
                    "the O(zeta^2) term is really there"
                );
            }
        }
    }

    /// The contact force is the wheel's share of the spring force at the undamped peak,
    /// and the smoothed peak of a sampled history finds the analytic one.
    #[test]
    fn contact_share_and_smoothed_peak() {
        let l = lumped(0.0);
        let share = l.wheel_share();
        assert!((share - 1000.0 / 1300.0).abs() < 1e-15);
        let spring = l.spring_force_peak() - l.static_load;
        let contact = l.contact_force_peak() - l.static_load;
        assert!((contact - share * spring).abs() < 1e-9 * spring);
        let dt = 1e-5;
        let f: Vec<f64> = (0..4000)
            .map(|i| l.contact_force_at(i as f64 * dt))
            .collect();
        let t = l.period();
        let (at, v) = smoothed_peak(&f, dt, t / 8.0, t / 16.0, t / 2.0).unwrap();
        // A centred mean over T/8 of a cosine peak lowers it by sinc(pi/8) = 0.9745.
        let sinc = (std::f64::consts::PI / 8.0).sin() / (std::f64::consts::PI / 8.0);
        assert!(((v - l.static_load) / contact - sinc).abs() < 1e-3);
        assert!((at - t / 4.0).abs() < 2.0 * dt);
        // A search interval that misses the hump has no interior peak.
        assert!(smoothed_peak(&f, dt, t / 8.0, t / 2.0, 0.6 * t).is_none());
    }
}
