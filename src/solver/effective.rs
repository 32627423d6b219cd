//! The condensed factor-once solve of `(k K + m M + c C) x = b` for the track, in real
//! arithmetic (the time step, statics, eigenvalue counts) or complex arithmetic (the
//! harmonic solve, `k = 1, m = -w^2, c = i w`).
//!
//! Each support's sleeper and ballast DOFs couple only to their own rail node, so they are
//! condensed exactly (static condensation of a 2x2 block per sleeper) onto a rail-only band
//! of half-bandwidth 3: the Schur complement `K_rr - K_rs K_ss^-1 K_sr` changes only the
//! diagonal entry of each sleeper's rail DOF. A solve is then: condense the right-hand side
//! (local), one factorised solve over the rail (the only sequential part), and recover the
//! sleeper and ballast DOFs (local). The rail band is half the length of the full system's
//! band.
//!
//! The rail factor is a type parameter ([`RailFactor`]): the time step uses the two-ended
//! block factor ([`TwoEndedFactor`], [`EffectiveSolver`]), the harmonic solve the banded
//! `L D L^T` from the left end ([`crate::solver::harmonic::DynamicStiffness`]).
//!
//! With Zhai's ballast shear coupling the supports are not independent; [`TrackFactor`]
//! then uses [`Sheared`], which condenses only the sleepers. Without it the arithmetic is
//! exactly that of [`Condensed`].

use super::blocktri::TwoEndedFactor;
use super::sheared::Sheared;
use crate::error::FactorError;
use crate::fem::assembly::TrackSystem;
use crate::numeric::{Scalar, SymBand};

/// Coefficients of an effective matrix `k K + m M + c C`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Combination<T = f64> {
    /// Factor on the stiffness K.
    pub k: T,
    /// Factor on the mass M.
    pub m: T,
    /// Factor on the damping C.
    pub c: T,
}

impl Combination {
    /// K alone: the static stiffness.
    pub const STATIC: Combination = Combination {
        k: 1.0,
        m: 0.0,
        c: 0.0,
    };
    /// M alone: for the initial acceleration.
    pub const MASS: Combination = Combination {
        k: 0.0,
        m: 1.0,
        c: 0.0,
    };
}

/// A factorisation of the condensed rail band, and its solve.
pub trait RailFactor<T>: Sized {
    /// Factorise `a`; on failure, the rail DOF at which a pivot vanished.
    fn factor(a: &SymBand<T>) -> Result<Self, usize>;
    /// Solve `A x = b` in place, `x` over the rail DOFs.
    fn solve_in_place(&self, x: &mut [T]);
}

impl RailFactor<f64> for TwoEndedFactor {
    fn factor(a: &SymBand) -> Result<Self, usize> {
        TwoEndedFactor::new(a).map_err(|node| 2 * node)
    }

    #[inline(always)]
    fn solve_in_place(&self, x: &mut [f64]) {
        TwoEndedFactor::solve_in_place(self, x);
    }
}

/// The condensed factorisation of `k K + m M + c C` in scalar `T`, the rail factorised by
/// `F`.
#[derive(Debug, Clone)]
pub struct Condensed<T, F> {
    rail: F,
    nr: usize,
    rail_dof: Vec<usize>,
    /// Effective pad coupling `k k_p + c c_p` per support.
    pad: Vec<T>,
    /// Entries of the inverse of each support's 2x2 block (sleeper, ballast).
    inv00: Vec<T>,
    inv01: Vec<T>,
    inv11: Vec<T>,
    /// Number of negative pivots of the 2x2 support blocks (for inertia counts).
    support_negatives: usize,
    fixed: Vec<usize>,
}

/// The real condensed solve of the time step, the statics and the eigenvalue counts.
pub type EffectiveSolver = TrackFactor<f64, TwoEndedFactor>;

/// The factorised `k K + m M + c C` of a track: the per-support condensation when the
/// supports are independent, the sleeper-only condensation with the ballast shear
/// coupling.
#[derive(Debug, Clone)]
pub enum TrackFactor<T, F> {
    /// Independent supports: [`Condensed`] with the rail factor `F`.
    Local(Condensed<T, F>),
    /// Ballast masses coupled by shear springs and dampers: [`Sheared`].
    Sheared(Sheared<T>),
}

impl<T: Scalar, F: RailFactor<T>> TrackFactor<T, F> {
    /// Build and factorise for `comb` (see [`Condensed::new`] and [`Sheared::new`]).
    pub fn new(sys: &TrackSystem, comb: Combination<T>) -> Result<Self, FactorError> {
        if sys.supports.ballast_shear.is_some() {
            Sheared::new(sys, comb).map(TrackFactor::Sheared)
        } else {
            Condensed::new(sys, comb).map(TrackFactor::Local)
        }
    }

    /// Solve in place (full layout); see [`Condensed::solve_in_place`].
    #[inline]
    pub fn solve_in_place(&self, x: &mut [T]) {
        match self {
            TrackFactor::Local(c) => c.solve_in_place(x),
            TrackFactor::Sheared(s) => s.solve_in_place(x),
        }
    }
}

impl EffectiveSolver {
    /// Solve in place a right-hand side that is `+0` but at the DOFs `dofs` (full layout):
    /// the response to point loads, the same numbers as [`TrackFactor::solve_in_place`]
    /// bit for bit ([`Condensed::solve_loaded`]; with the ballast shear coupling, the full
    /// solve).
    pub fn solve_loaded(&self, x: &mut [f64], dofs: impl IntoIterator<Item = usize>) {
        match self {
            TrackFactor::Local(c) => c.solve_loaded(x, dofs),
            TrackFactor::Sheared(s) => s.solve_in_place(x),
        }
    }

    /// Number of negative eigenvalues of the full (uncondensed) matrix (Sylvester's law on
    /// the block elimination).
    pub fn negative_eigenvalues(&self) -> usize {
        match self {
            TrackFactor::Local(c) => c.negative_eigenvalues(),
            TrackFactor::Sheared(s) => s.negative_eigenvalues(),
        }
    }
}

impl<T: Scalar, F: RailFactor<T>> Condensed<T, F> {
    /// Build the condensed matrix for `comb` and factorise it. Fixed rail DOFs get an
    /// identity row, so their solution is exactly the (zeroed) right-hand side.
    pub fn new(sys: &TrackSystem, comb: Combination<T>) -> Result<Self, FactorError> {
        let nr = sys.rail_dofs();
        let mut a = SymBand::zeros(nr, sys.rail_stiffness.bandwidth());
        a.add_scaled(comb.k, &sys.rail_stiffness);
        a.add_scaled(comb.m, &sys.rail_mass);
        a.add_scaled(comb.c, &sys.rail_damping);
        let s = &sys.supports;
        let ns = s.len();
        let mut pad = Vec::with_capacity(ns);
        let (mut inv00, mut inv01, mut inv11) = (
            Vec::with_capacity(ns),
            Vec::with_capacity(ns),
            Vec::with_capacity(ns),
        );
        let mut support_negatives = 0;
        for j in 0..ns {
            let kp = comb.k * s.k_pad[j] + comb.c * s.c_pad[j];
            let kb = comb.k * s.k_ballast[j] + comb.c * s.c_ballast[j];
            let kg = comb.k * s.k_subgrade[j] + comb.c * s.c_subgrade[j];
            let aa = kp + kb + comb.m * s.m_sleeper[j];
            let bb = kb + kg + comb.m * s.m_ballast[j];
            let det = aa * bb - kb * kb;
            let singular = FactorError::SupportSingular { sleeper: j };
            if det == T::ZERO || !det.is_finite() {
                return Err(singular);
            }
            support_negatives += T::block_negatives(aa, det).ok_or(singular)?;
            pad.push(kp);
            inv00.push(bb / det);
            inv01.push(kb / det);
            inv11.push(aa / det);
            // Rail diagonal: + k_p (spring to the sleeper) - k_p^2 (K_ss^-1)_00 (condensation).
            a.add(s.rail_dof[j], s.rail_dof[j], kp - kp * kp * bb / det);
        }
        for &d in &sys.mesh.fixed_dofs {
            a.constrain(d);
        }
        let rail = F::factor(&a).map_err(|dof| FactorError::Singular { dof })?;
        Ok(Condensed {
            rail,
            nr,
            rail_dof: s.rail_dof.clone(),
            pad,
            inv00,
            inv01,
            inv11,
            support_negatives,
            fixed: sys.mesh.fixed_dofs.clone(),
        })
    }

    /// Solve in place: `x` holds the right-hand side on entry (full layout) and the solution
    /// on exit. Fixed rail DOFs' right-hand side entries are ignored (set to zero).
    pub fn solve_in_place(&self, x: &mut [T]) {
        self.solve_with(x, true, |rail| self.rail.solve_in_place(rail));
    }

    /// The solve's three parts: condense the supports' right-hand side onto the rail (when
    /// `condense`; skipped only where it would add zeros), solve the rail with
    /// `rail_solve`, recover the sleepers and ballast masses.
    fn solve_with(&self, x: &mut [T], condense: bool, rail_solve: impl FnOnce(&mut [T])) {
        let nr = self.nr;
        let ns = self.rail_dof.len();
        for &d in &self.fixed {
            x[d] = T::ZERO;
        }
        let (rail, sup) = x.split_at_mut(nr);
        let (sl, bl) = sup.split_at_mut(ns);
        // Slices cut to `ns` up front: no bounds checks in the loops but the rail index.
        let (sl, bl) = (&mut sl[..ns], &mut bl[..ns]);
        let (rail_dof, pad) = (&self.rail_dof[..ns], &self.pad[..ns]);
        let (i00, i01, i11) = (&self.inv00[..ns], &self.inv01[..ns], &self.inv11[..ns]);
        if condense {
            // Condense: b_r += k_p * (K_ss^-1 b_s)_0 (the coupling block is -k_p).
            for j in 0..ns {
                let y0 = i00[j] * sl[j] + i01[j] * bl[j];
                rail[rail_dof[j]] += pad[j] * y0;
            }
        }
        rail_solve(rail);
        // Recover: (s, b) = K_ss^-1 (b_s + k_p w, b_b).
        for j in 0..ns {
            let rs = sl[j] + pad[j] * rail[rail_dof[j]];
            let rb = bl[j];
            sl[j] = i00[j] * rs + i01[j] * rb;
            bl[j] = i01[j] * rs + i11[j] * rb;
        }
    }
}

impl Condensed<f64, TwoEndedFactor> {
    /// Solve in place a right-hand side that is `+0` but at the DOFs `dofs` (full layout),
    /// such as [`crate::solver::stepper::add_loads`] builds on zeros. With loads on the rail
    /// only, no support is condensed: each would add `k_p (0 + 0)`, a zero, to a rail entry
    /// that is `+0` or not zero (sums of loads are never `-0`), which changes nothing; and
    /// the rail's chains start at the loaded nodes ([`TwoEndedFactor::solve_loaded`]). A
    /// load on a support (a hanging sleeper's gap) takes the full solve. The result is that
    /// of [`Condensed::solve_in_place`], bit for bit (tested).
    pub fn solve_loaded(&self, x: &mut [f64], dofs: impl IntoIterator<Item = usize>) {
        let nr = self.nr;
        let (mut lo, mut hi) = (usize::MAX, 0);
        for d in dofs {
            if d >= nr {
                return self.solve_in_place(x);
            }
            (lo, hi) = (lo.min(d / 2), hi.max(d / 2));
        }
        if lo > hi {
            (lo, hi) = (0, 0);
        }
        self.solve_with(x, false, |rail| self.rail.solve_loaded(rail, lo, hi));
    }

    /// Number of negative eigenvalues of the full (uncondensed) matrix, by Sylvester's law
    /// applied to the block elimination (support blocks, then the Schur complement).
    pub fn negative_eigenvalues(&self) -> usize {
        self.rail.negative_eigenvalues() + self.support_negatives
    }
}
