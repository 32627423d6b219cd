//! The harmonic (frequency-domain) solve of the track: `(K - w^2 M + i w C) u = F` for a
//! steady vibration `Re(u e^(i w t))` under a force `Re(F e^(i w t))`.
//!
//! It is the complex twin of [`crate::solver::effective`]: each support's sleeper and
//! ballast DOFs are condensed exactly onto their rail node (a complex 2x2 block per
//! sleeper), and the rail band (complex symmetric, not Hermitian) is factorised as
//! `L D L^T` without pivoting. Damping keeps the pivots away from zero at every real
//! frequency of a damped track; an undamped track at one of its natural frequencies gives
//! a singular pivot, reported as an error.

use nalgebra::Complex;

use super::effective::FactorError;
use crate::fem::assembly::TrackSystem;

/// A complex number, for dynamic stiffnesses (N/m) and receptances (m/N).
pub type C64 = Complex<f64>;

/// The factorised dynamic stiffness `K - w^2 M + i w C` of the track at one angular
/// frequency `w` (rad/s), condensed onto the rail.
#[derive(Debug, Clone)]
pub struct DynamicStiffness {
    /// Angular frequency, rad/s.
    pub omega: f64,
    n: usize,
    bw: usize,
    /// `L` below the diagonal and `D` on it, row by row: `f[i * (bw + 1) + k] = (i, i - k)`.
    f: Vec<C64>,
    fixed: Vec<usize>,
}

impl DynamicStiffness {
    /// Build and factorise the condensed dynamic stiffness at `omega` (rad/s).
    pub fn new(sys: &TrackSystem, omega: f64) -> Result<DynamicStiffness, FactorError> {
        let n = sys.rail_dofs();
        let bw = sys.rail_stiffness.bandwidth();
        let w2 = omega * omega;
        let mut f = vec![C64::new(0.0, 0.0); n * (bw + 1)];
        for i in 0..n {
            for k in 0..=bw.min(i) {
                let j = i - k;
                f[i * (bw + 1) + k] = C64::new(
                    sys.rail_stiffness.get(i, j) - w2 * sys.rail_mass.get(i, j),
                    omega * sys.rail_damping.get(i, j),
                );
            }
        }
        let s = &sys.supports;
        for j in 0..s.len() {
            let spring = |k: f64, c: f64| C64::new(k, omega * c);
            let kp = spring(s.k_pad[j], s.c_pad[j]);
            let kb = spring(s.k_ballast[j], s.c_ballast[j]);
            let kg = spring(s.k_subgrade[j], s.c_subgrade[j]);
            let aa = kp + kb - w2 * s.m_sleeper[j];
            let bb = kb + kg - w2 * s.m_ballast[j];
            let det = aa * bb - kb * kb;
            if det.norm() == 0.0 || !det.is_finite() {
                return Err(FactorError::SupportSingular(j));
            }
            // Rail diagonal: + k_p - k_p^2 (K_ss^-1)_00, as in the real condensation.
            f[s.rail_dof[j] * (bw + 1)] += kp - kp * kp * bb / det;
        }
        for &d in &sys.mesh.fixed_dofs {
            for k in 0..=bw {
                f[d * (bw + 1) + k] = C64::new(0.0, 0.0);
                if d + k < n && k > 0 {
                    f[(d + k) * (bw + 1) + k] = C64::new(0.0, 0.0);
                }
            }
            f[d * (bw + 1)] = C64::new(1.0, 0.0);
        }
        factor(&mut f, n, bw)?;
        Ok(DynamicStiffness {
            omega,
            n,
            bw,
            f,
            fixed: sys.mesh.fixed_dofs.clone(),
        })
    }

    /// Solve `A x = b` in place (rail DOFs only; fixed DOFs' entries are set to zero).
    pub fn solve_in_place(&self, x: &mut [C64]) {
        let (n, bw, f) = (self.n, self.bw, &self.f);
        for &d in &self.fixed {
            x[d] = C64::new(0.0, 0.0);
        }
        for i in 0..n {
            let mut s = x[i];
            for k in 1..=bw.min(i) {
                s -= f[i * (bw + 1) + k] * x[i - k];
            }
            x[i] = s;
        }
        for i in 0..n {
            x[i] /= f[i * (bw + 1)];
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for k in 1..=bw.min(n - 1 - i) {
                s -= f[(i + k) * (bw + 1) + k] * x[i + k];
            }
            x[i] = s;
        }
    }
}

/// `L D L^T` of a complex symmetric band in place; `Err` names the rail DOF whose pivot
/// vanished.
fn factor(f: &mut [C64], n: usize, bw: usize) -> Result<(), FactorError> {
    let at = |i: usize, j: usize| i * (bw + 1) + (i - j);
    for i in 0..n {
        let j0 = i.saturating_sub(bw);
        for j in j0..i {
            // A[i][j] - sum_k L[i][k] D[k] L[j][k], then divide by D[j].
            let mut s = f[at(i, j)];
            for k in j0.max(j.saturating_sub(bw))..j {
                s -= f[at(i, k)] * f[at(k, k)] * f[at(j, k)];
            }
            f[at(i, j)] = s / f[at(j, j)];
        }
        let mut d = f[at(i, i)];
        for k in j0..i {
            let l = f[at(i, k)];
            d -= l * l * f[at(k, k)];
        }
        if d.norm() == 0.0 || !d.is_finite() {
            return Err(FactorError::Singular(i));
        }
        f[at(i, i)] = d;
    }
    Ok(())
}

/// The point receptance of the rail at `x` (m): the complex rail displacement at `x` per
/// unit harmonic force at `x`, m/N, for angular frequency `omega` (rad/s). Its inverse is
/// the track's dynamic stiffness as a wheel at `x` feels it (rigid contact). `None` off
/// the rail.
pub fn point_receptance(sys: &TrackSystem, x: f64, omega: f64) -> Option<Result<C64, FactorError>> {
    let (dofs, weights) = sys.mesh.point(x)?;
    Some(DynamicStiffness::new(sys, omega).map(|a| {
        let mut u = vec![C64::new(0.0, 0.0); sys.rail_dofs()];
        for k in 0..4 {
            u[dofs[k]] += weights[k];
        }
        a.solve_in_place(&mut u);
        (0..4).map(|k| u[dofs[k]] * weights[k]).sum()
    }))
}
