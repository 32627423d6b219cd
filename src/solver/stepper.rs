//! One time step of the linear track under given rail loads, with the effective matrix
//! factorised once.
//!
//! The step is split into its parts so that couplings (the vehicle's contact forces) can add
//! loads by superposition between the solve and the update: [`TrackStepper::solve_free`]
//! solves for the displacement `z` with the known loads, [`TrackStepper::influence`] gives
//! the response of `z` to a unit rail load, and [`TrackStepper::finish`] updates the state.

use super::effective::EffectiveSolver;
use super::scheme::{Coefficients, Method};
use crate::error::FactorError;
use crate::fem::assembly::TrackSystem;
use crate::numeric::SymBand;

/// The dynamic state `(u, v, a)` at time `t`, full DOF layout (see
/// [`crate::fem::assembly`]): displacement m (or rad), velocity m/s, acceleration m/s^2.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Step index (0 at t = 0).
    pub step: u64,
    /// Displacements, positive downward.
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
}

impl State {
    /// The track at rest, unloaded.
    pub fn at_rest(n: usize) -> State {
        State {
            t: 0.0,
            step: 0,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
        }
    }
}

/// A vertical point force on the rail, distributed to the 4 DOFs of its element through the
/// Hermite shape functions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailLoad {
    /// The element's DOFs `(w1, theta1, w2, theta2)`.
    pub dofs: [usize; 4],
    /// Shape function values at the load.
    pub weights: [f64; 4],
    /// Force, N, positive downward.
    pub force: f64,
}

/// A band stored by diagonals for a vectorisable product: `d[k][i] = A[i][i + k - bw]`.
#[derive(Debug, Clone)]
struct Diagonals {
    bw: usize,
    d: Vec<Vec<f64>>,
}

impl Diagonals {
    fn from_band(a: &SymBand) -> Diagonals {
        let (n, bw) = (a.order(), a.bandwidth());
        let d = (0..=2 * bw)
            .map(|k| {
                (0..n)
                    .map(|i| {
                        let j = i as isize + k as isize - bw as isize;
                        if j < 0 || j >= n as isize {
                            0.0
                        } else {
                            a.get(i, j as usize)
                        }
                    })
                    .collect()
            })
            .collect();
        Diagonals { bw, d }
    }
}

/// `out = M x + C y` for two bands stored by diagonals, `xp` and `yp` padded by `bw` zeros
/// on both sides. One pass over the rows: every output is written once.
fn mass_damping_product(m: &Diagonals, xp: &[f64], c: &Diagonals, yp: &[f64], out: &mut [f64]) {
    let n = out.len();
    if m.bw == 3 && c.bw == 3 {
        let (m0, m1, m2, m3, m4, m5, m6) = (
            &m.d[0][..n],
            &m.d[1][..n],
            &m.d[2][..n],
            &m.d[3][..n],
            &m.d[4][..n],
            &m.d[5][..n],
            &m.d[6][..n],
        );
        let (c0, c1, c2, c3, c4, c5, c6) = (
            &c.d[0][..n],
            &c.d[1][..n],
            &c.d[2][..n],
            &c.d[3][..n],
            &c.d[4][..n],
            &c.d[5][..n],
            &c.d[6][..n],
        );
        let (x, y) = (&xp[..n + 6], &yp[..n + 6]);
        for i in 0..n {
            out[i] = m0[i] * x[i]
                + m1[i] * x[i + 1]
                + m2[i] * x[i + 2]
                + m3[i] * x[i + 3]
                + m4[i] * x[i + 4]
                + m5[i] * x[i + 5]
                + m6[i] * x[i + 6]
                + (c0[i] * y[i]
                    + c1[i] * y[i + 1]
                    + c2[i] * y[i + 2]
                    + c3[i] * y[i + 3]
                    + c4[i] * y[i + 4]
                    + c5[i] * y[i + 5]
                    + c6[i] * y[i + 6]);
        }
        return;
    }
    out.fill(0.0);
    for (band, vp) in [(m, xp), (c, yp)] {
        for (k, diag) in band.d.iter().enumerate() {
            let vs = &vp[k..k + n];
            for ((o, a), v) in out.iter_mut().zip(diag).zip(vs) {
                *o += a * v;
            }
        }
    }
}

/// The stepper: constant matrices, factor and work buffers.
#[derive(Debug, Clone)]
pub struct TrackStepper {
    c: Coefficients,
    solver: EffectiveSolver,
    mass: Diagonals,
    damp: Diagonals,
    nr: usize,
    ns: usize,
    bw: usize,
    // Support constants.
    rail_dof: Vec<usize>,
    c_pad: Vec<f64>,
    c_bal: Vec<f64>,
    c_sub: Vec<f64>,
    m_sl: Vec<f64>,
    m_bl: Vec<f64>,
    /// Shear damping between neighbouring ballast masses, N s/m (Zhai's coupling), if any.
    c_shear: Option<f64>,
    // Work buffers: padded rail x and y, support x and y, right-hand side / solution.
    xp: Vec<f64>,
    yp: Vec<f64>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    z: Vec<f64>,
    work: Vec<f64>,
}

/// A bound on |u| (m) beyond which a track solution is taken as diverged: no real track
/// moves a metre.
pub const DIVERGENCE_LIMIT_M: f64 = 1.0;

/// Magnitude (m, m/s, m/s^2) below which a state value is set to exactly zero at each step.
/// A long free decay otherwise drives the state into subnormal floats (below 2.2e-308),
/// where every operation is up to about 100 times slower: 35 s of decay of the paper's
/// track made steps about 50 times slower. 1e-200 is far below anything physical (the
/// Planck length is 1.6e-35 m) and far enough above the subnormal range that a value at it,
/// times any coefficient of the update or the matrices (1e-12 to 1e12), stays normal.
pub const FLUSH_BELOW: f64 = 1e-200;

/// `x`, or zero when `|x| <` [`FLUSH_BELOW`] (written so that it vectorises).
#[inline(always)]
pub fn flush_tiny(x: f64) -> f64 {
    if x.abs() < FLUSH_BELOW {
        0.0
    } else {
        x
    }
}

impl TrackStepper {
    /// Build for `method` and time step `dt` (s): factorises `K + k_m M + k_c C` once.
    pub fn new(sys: &TrackSystem, method: &Method, dt: f64) -> Result<TrackStepper, FactorError> {
        let c = method.coefficients(dt);
        let solver = EffectiveSolver::new(sys, c.combination())?;
        let nr = sys.rail_dofs();
        let ns = sys.supports.len();
        let bw = sys.rail_mass.bandwidth();
        let s = &sys.supports;
        Ok(TrackStepper {
            c,
            solver,
            mass: Diagonals::from_band(&sys.rail_mass),
            damp: Diagonals::from_band(&sys.rail_damping),
            nr,
            ns,
            bw,
            rail_dof: s.rail_dof.clone(),
            c_pad: s.c_pad.clone(),
            c_bal: s.c_ballast.clone(),
            c_sub: s.c_subgrade.clone(),
            m_sl: s.m_sleeper.clone(),
            m_bl: s.m_ballast.clone(),
            c_shear: s.ballast_shear.map(|b| b.damping).filter(|&c| c != 0.0),
            xp: vec![0.0; nr + 2 * bw],
            yp: vec![0.0; nr + 2 * bw],
            xs: vec![0.0; 2 * ns],
            ys: vec![0.0; 2 * ns],
            z: vec![0.0; nr + 2 * ns],
            work: vec![0.0; nr + 2 * ns],
        })
    }

    /// Solve for `z` (the displacement at `t + dt`, or at the collocation point) under the
    /// rail loads at `t` and `t + dt`. The result stays in the stepper until
    /// [`TrackStepper::finish`].
    pub fn solve_free(&mut self, s: &State, loads_t: &[RailLoad], loads_next: &[RailLoad]) {
        let c = &self.c;
        let (nr, ns, bw) = (self.nr, self.ns, self.bw);
        // x = mu u + mv v + ma a (mass term), y = cu u + cv v + ca a (damping term).
        let combine = |u: &[f64], v: &[f64], a: &[f64], x: &mut [f64], y: &mut [f64]| {
            for ((((x, y), u), v), a) in x.iter_mut().zip(y.iter_mut()).zip(u).zip(v).zip(a) {
                *x = c.mu * u + c.mv * v + c.ma * a;
                *y = c.cu * u + c.cv * v + c.ca * a;
            }
        };
        combine(
            &s.u[..nr],
            &s.v[..nr],
            &s.a[..nr],
            &mut self.xp[bw..bw + nr],
            &mut self.yp[bw..bw + nr],
        );
        combine(
            &s.u[nr..],
            &s.v[nr..],
            &s.a[nr..],
            &mut self.xs,
            &mut self.ys,
        );
        let z = &mut self.z;
        mass_damping_product(&self.mass, &self.xp, &self.damp, &self.yp, &mut z[..nr]);
        let (zr, zs) = z.split_at_mut(nr);
        let (zsl, zbl) = zs.split_at_mut(ns);
        // Every per-sleeper slice cut to `ns` up front, so the loop carries no bounds checks
        // but the rail index.
        let (xsl, xbl) = self.xs.split_at(ns);
        let (ysl, ybl) = self.ys.split_at(ns);
        let (zsl, zbl, xbl, ybl) = (&mut zsl[..ns], &mut zbl[..ns], &xbl[..ns], &ybl[..ns]);
        let (rail_dof, c_pad, c_bal) = (&self.rail_dof[..ns], &self.c_pad[..ns], &self.c_bal[..ns]);
        let (m_sl, m_bl, c_sub) = (&self.m_sl[..ns], &self.m_bl[..ns], &self.c_sub[..ns]);
        let yr = &self.yp[bw..bw + nr];
        for j in 0..ns {
            let r = rail_dof[j];
            let pad = c_pad[j] * (yr[r] - ysl[j]);
            let bal = c_bal[j] * (ysl[j] - ybl[j]);
            zr[r] += pad;
            zsl[j] = m_sl[j] * xsl[j] - pad + bal;
            zbl[j] = m_bl[j] * xbl[j] - bal + c_sub[j] * ybl[j];
        }
        if let Some(c) = self.c_shear {
            // The shear dashpots between neighbouring ballast masses.
            for j in 0..ns.saturating_sub(1) {
                let f = c * (ybl[j] - ybl[j + 1]);
                zbl[j] += f;
                zbl[j + 1] -= f;
            }
        }
        for (loads, w) in [(loads_t, c.w0), (loads_next, c.w1)] {
            if w != 0.0 {
                add_loads(zr, loads, w);
            }
        }
        self.solver.solve_in_place(z);
    }

    /// The solved `z` (full layout).
    pub fn solution(&self) -> &[f64] {
        &self.z
    }

    /// Add the response to rail loads, `K_eff^-1 F`, to the solved `z` (superposition: the
    /// contact forces of a coupled vehicle). The work buffer holds zeros between calls.
    pub fn add_load_response(&mut self, loads: &[RailLoad]) {
        let w = &mut self.work;
        add_loads(w, loads, 1.0);
        self.solver
            .solve_loaded(w, loads.iter().flat_map(|l| l.dofs));
        for (z, x) in self.z.iter_mut().zip(w.iter_mut()) {
            *z += *x;
            *x = 0.0;
        }
    }

    /// The response of `z` to a unit load vector `f` (full layout): `K_eff^-1 f`, in place.
    pub fn influence(&self, f: &mut [f64]) {
        self.solver.solve_in_place(f);
    }

    /// Update the state to `t + dt` from the solved `z`, values below [`FLUSH_BELOW`] set to
    /// zero. Returns false if any displacement left [`DIVERGENCE_LIMIT_M`] or is not finite.
    pub fn finish(&self, s: &mut State) -> bool {
        let c = &self.c;
        let mut ok = true;
        for (((u, v), a), &z) in
            s.u.iter_mut()
                .zip(s.v.iter_mut())
                .zip(s.a.iter_mut())
                .zip(&self.z)
        {
            let (un, vn, an) = c.update(*u, *v, *a, z);
            let un = flush_tiny(un);
            *u = un;
            *v = flush_tiny(vn);
            *a = flush_tiny(an);
            ok &= un.abs() <= DIVERGENCE_LIMIT_M;
        }
        s.t = (s.step + 1) as f64 * c.dt;
        s.step += 1;
        ok
    }
}

/// `out[dof] += w * F * N` for each load.
pub fn add_loads(out: &mut [f64], loads: &[RailLoad], w: f64) {
    for l in loads {
        for k in 0..4 {
            out[l.dofs[k]] += w * l.force * l.weights[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{add_loads, flush_tiny, RailLoad, State, TrackStepper, FLUSH_BELOW};
    use crate::fem::assembly::TrackSystem;
    use crate::model::method::Method;
    use crate::model::track::Track;

    /// The contact loads' response, solved from the loaded nodes without condensing the
    /// unloaded supports, against the full solve of the same right-hand side added to the
    /// same `z`, bit for bit, on the paper's track at the time step's matrix (Wilson-theta,
    /// dt = 0.1 ms) after a free solve: a bogie's wheels, one wheel by each (clamped) end,
    /// loads on both sides of the middle node, a load on a sleeper and its ballast mass (a
    /// hanging sleeper's gap), and none. Repeated calls find the work buffer cleared.
    #[test]
    fn load_response_is_the_full_solve_bit_for_bit() {
        let sys = TrackSystem::assemble(&Track::paper());
        let method = Method::WilsonTheta { theta: 1.4 };
        let mut stepper = TrackStepper::new(&sys, &method, 1e-4).unwrap();
        let n = sys.dofs();
        let at = |x: f64, force: f64| {
            let (dofs, weights) = sys.mesh.point(x).unwrap();
            RailLoad {
                dofs,
                weights,
                force,
            }
        };
        stepper.solve_free(&State::at_rest(n), &[at(30.0, 1e5)], &[at(30.005, 1e5)]);
        let length = sys.mesh.length();
        let (nr, ns) = (sys.rail_dofs(), sys.supports.len());
        let gap = RailLoad {
            dofs: [nr + ns / 3, nr + ns + ns / 3, nr + ns / 3, nr + ns / 3],
            weights: [-1.0, 1.0, 0.0, 0.0],
            force: 2e3,
        };
        let cases: Vec<Vec<RailLoad>> = vec![
            [20.0, 22.5, 37.0, 39.5].map(|x| at(x, 8e4)).to_vec(),
            vec![at(0.01, 5e4), at(length - 0.01, 5e4)],
            vec![at(length / 2.0 - 1.0, 1e5), at(length / 2.0 + 2.0, 1e5)],
            vec![at(40.0, 1e5), gap],
            vec![],
        ];
        for loads in &cases {
            let mut full = stepper.clone();
            stepper.add_load_response(loads);
            let mut w = vec![0.0; n];
            add_loads(&mut w, loads, 1.0);
            full.influence(&mut w);
            for (z, x) in full.z.iter_mut().zip(&w) {
                *z += x;
            }
            let bits = |z: &[f64]| z.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&stepper.z), bits(&full.z), "{} loads", loads.len());
            assert!(stepper.work.iter().all(|w| w.to_bits() == 0));
        }
    }

    /// Values below the threshold, subnormals among them, become zero; the threshold itself,
    /// ordinary values, infinities and NaN pass unchanged (the divergence check must still
    /// see NaN).
    #[test]
    fn flush_tiny_keeps_everything_but_tiny_values() {
        let subnormal = f64::MIN_POSITIVE / 4.0;
        assert!(subnormal.is_subnormal());
        for x in [
            subnormal,
            -subnormal,
            5e-324,
            f64::MIN_POSITIVE,
            1e-250,
            -1e-201,
        ] {
            assert_eq!(flush_tiny(x), 0.0, "{x:e}");
        }
        for x in [FLUSH_BELOW, -FLUSH_BELOW, 0.0, 1e-3, -2.5, f64::INFINITY] {
            assert_eq!(flush_tiny(x).to_bits(), x.to_bits(), "{x:e}");
        }
        assert!(flush_tiny(f64::NAN).is_nan());
    }
}
