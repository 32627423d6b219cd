//! Symmetric block-tridiagonal matrices with 2x2 blocks (one block per rail node) and their
//! factorisation from both ends at once.
//!
//! A Hermite beam couples each node only to its neighbours, so the rail's matrices are
//! block tridiagonal. Forward and backward substitution are sequential chains; factorising
//! from the left end and from the right end towards a middle node (a one-node nested
//! dissection, "burn at both ends") gives two independent chains of half the length, which
//! the processor runs side by side. The middle node's 2x2 Schur complement joins them.
//!
//! Block notation: `D_i` is the diagonal block of node i, `E_i` the block coupling node
//! `i + 1` (rows) to node `i` (columns). Left part: `S_0 = D_0`,
//! `S_i = D_i - E_{i-1} S_{i-1}^-1 E_{i-1}^T`; right part mirrored with `T_i`.

use crate::numeric::SymBand;

/// A 2x2 matrix, row major.
pub type M2 = [[f64; 2]; 2];

fn mul(a: &M2, b: &M2) -> M2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

fn sub(a: &M2, b: &M2) -> M2 {
    [
        [a[0][0] - b[0][0], a[0][1] - b[0][1]],
        [a[1][0] - b[1][0], a[1][1] - b[1][1]],
    ]
}

fn transpose(a: &M2) -> M2 {
    [[a[0][0], a[1][0]], [a[0][1], a[1][1]]]
}

/// Inverse of a symmetric 2x2 block and its number of negative eigenvalues, or `None` if
/// singular.
fn inverse_sym(a: &M2) -> Option<(M2, usize)> {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let tr = a[0][0] + a[1][1];
    // Eigenvalues have product det and sum tr.
    let negatives = if det < 0.0 {
        1
    } else if tr < 0.0 {
        2
    } else {
        0
    };
    Some((
        [
            [a[1][1] / det, -a[0][1] / det],
            [-a[1][0] / det, a[0][0] / det],
        ],
        negatives,
    ))
}

#[inline(always)]
fn mv(a: &M2, x: [f64; 2]) -> [f64; 2] {
    [
        a[0][0] * x[0] + a[0][1] * x[1],
        a[1][0] * x[0] + a[1][1] * x[1],
    ]
}

/// The factorisation from both ends. Nodes `0..c` are eliminated from the left, nodes
/// `c+1..n` from the right, node `c` last.
#[derive(Debug, Clone)]
pub struct TwoEndedFactor {
    nodes: usize,
    c: usize,
    /// Left: `G_i = E_{i-1} S_{i-1}^-1` (i = 1..=c), used in forward substitution.
    g: Vec<M2>,
    /// Left: `S_i^-1` and `F_i = S_i^-1 E_i^T` (i < c), used in back substitution.
    s_inv: Vec<M2>,
    f: Vec<M2>,
    /// Right: `H_i = E_i^T T_{i+1}^-1` (i = c..n-1), forward from the right.
    h: Vec<M2>,
    /// Right: `T_i^-1` and `J_i = T_i^-1 E_{i-1}` (i > c).
    t_inv: Vec<M2>,
    j: Vec<M2>,
    /// Inverse of the middle node's Schur complement.
    mid_inv: M2,
    negatives: usize,
}

impl TwoEndedFactor {
    /// Factorise a [`SymBand`] of order `2 n` and half-bandwidth 3 whose structure is block
    /// tridiagonal in 2x2 node blocks (entries coupling nodes two apart must be zero; they
    /// are ignored). Returns the node at which a pivot block is singular on failure.
    pub fn new(a: &SymBand) -> Result<TwoEndedFactor, usize> {
        assert!(a.bandwidth() >= 3 && a.order().is_multiple_of(2) && a.order() >= 4);
        let n = a.order() / 2;
        let d = |i: usize| -> M2 {
            [
                [a.get(2 * i, 2 * i), a.get(2 * i, 2 * i + 1)],
                [a.get(2 * i + 1, 2 * i), a.get(2 * i + 1, 2 * i + 1)],
            ]
        };
        // E_i: rows of node i+1, columns of node i.
        let e = |i: usize| -> M2 {
            [
                [a.get(2 * i + 2, 2 * i), a.get(2 * i + 2, 2 * i + 1)],
                [a.get(2 * i + 3, 2 * i), a.get(2 * i + 3, 2 * i + 1)],
            ]
        };
        let c = n / 2;
        let mut negatives = 0;
        let zero = [[0.0; 2]; 2];
        let (mut g, mut s_inv, mut f) = (vec![zero; n], vec![zero; n], vec![zero; n]);
        let mut s = d(0);
        for i in 0..c {
            let (si, neg) = inverse_sym(&s).ok_or(i)?;
            negatives += neg;
            s_inv[i] = si;
            let ei = e(i);
            f[i] = mul(&si, &transpose(&ei));
            g[i + 1] = mul(&ei, &si);
            if i + 1 < c {
                s = sub(&d(i + 1), &mul(&g[i + 1], &transpose(&ei)));
            }
        }
        let (mut h, mut t_inv, mut j) = (vec![zero; n], vec![zero; n], vec![zero; n]);
        let mut t = d(n - 1);
        for i in (c + 1..n).rev() {
            let (ti, neg) = inverse_sym(&t).ok_or(i)?;
            negatives += neg;
            t_inv[i] = ti;
            let em = e(i - 1); // couples node i (rows) to node i-1 (columns)
            j[i] = mul(&ti, &em);
            h[i - 1] = mul(&transpose(&em), &ti);
            if i - 1 > c {
                t = sub(&d(i - 1), &mul(&h[i - 1], &em));
            }
        }
        let mut mid = d(c);
        if c > 0 {
            mid = sub(&mid, &mul(&g[c], &transpose(&e(c - 1))));
        }
        if c + 1 < n {
            mid = sub(&mid, &mul(&h[c], &e(c)));
        }
        let (mid_inv, neg) = inverse_sym(&mid).ok_or(c)?;
        negatives += neg;
        Ok(TwoEndedFactor {
            nodes: n,
            c,
            g,
            s_inv,
            f,
            h,
            t_inv,
            j,
            mid_inv,
            negatives,
        })
    }

    /// Number of negative eigenvalues (Sylvester's law on the block factorisation).
    pub fn negative_eigenvalues(&self) -> usize {
        self.negatives
    }

    /// Solve in place; `x` has length `2 n`, node-interleaved.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let (n, c) = (self.nodes, self.c);
        let (nodes, _) = x[..2 * n].as_chunks::<2>();
        let unloaded = |p: &[f64; 2]| p[0].to_bits() == 0 && p[1].to_bits() == 0;
        let lo = nodes[..c].iter().position(|p| !unloaded(p)).unwrap_or(c);
        let hi = (c + 1..n)
            .rev()
            .find(|&r| !unloaded(&nodes[r]))
            .unwrap_or(c);
        self.solve_loaded(x, lo, hi);
    }

    /// Solve in place a right-hand side that is `+0` at every node before `lo` and after
    /// `hi` (the loaded nodes, or a wider range), without searching for them: the same
    /// numbers as [`TwoEndedFactor::solve_in_place`], bit for bit.
    pub fn solve_loaded(&self, x: &mut [f64], lo: usize, hi: usize) {
        let (n, c) = (self.nodes, self.c);
        let (x, _) = x[..2 * n].as_chunks_mut::<2>();
        let sub = |b: [f64; 2], t: [f64; 2]| [b[0] - t[0], b[1] - t[1]];
        let (g, h) = (&self.g[..n], &self.h[..n]);
        // Forward, both ends at once: y_i = b_i - G_i y_{i-1} (left, i = 1..c),
        // z_i = b_i - H_i z_{i+1} (right, i = n-2 down to c+1). The two chains are
        // independent; running them in one loop lets the processor overlap them.
        //
        // A chain that starts on zeros stays zero: with `b_i = +0` and `y_{i-1} = +0`,
        // `G_i y_{i-1}` is a zero of either sign and `+0 - (+-0) = +0`, bit for bit. So each
        // chain starts at `lo` or `hi`, the first node from its end whose right-hand side is
        // not `+0` or one farther out (a load's response, an influence column: the chains
        // skip the unloaded part of the track), with the same values everywhere as the
        // full chains give.
        // The left chain runs over l = ls..c from y = x[ls - 1], the right one over
        // r = rs down to c + 1 from y = x[rs + 1].
        let ls = lo.min(c).max(1);
        let rs = if hi > c { hi } else { c }.min(n.saturating_sub(2));
        let (left, right) = (c.saturating_sub(ls), rs.saturating_sub(c));
        let both = left.min(right);
        let (mut yl, mut yr) = (x[ls - 1], x[(rs + 1).min(n - 1)]);
        for k in 0..both {
            let (l, r) = (ls + k, rs - k);
            yl = sub(x[l], mv(&g[l], yl));
            x[l] = yl;
            yr = sub(x[r], mv(&h[r], yr));
            x[r] = yr;
        }
        for l in ls + both..c {
            yl = sub(x[l], mv(&g[l], yl));
            x[l] = yl;
        }
        for r in (c + 1..=rs.saturating_sub(both)).rev() {
            yr = sub(x[r], mv(&h[r], yr));
            x[r] = yr;
        }
        // Middle node.
        let mut b = x[c];
        if c > 0 {
            b = sub(b, mv(&g[c], x[c - 1]));
        }
        if c + 1 < n {
            b = sub(b, mv(&h[c], x[c + 1]));
        }
        let xm = mv(&self.mid_inv, b);
        x[c] = xm;
        // Backward, both ends at once: x_i = S_i^-1 y_i - F_i x_{i+1} (left, i = c-1 down to
        // 0), x_i = T_i^-1 z_i - J_i x_{i-1} (right, i = c+1 .. n-1).
        let (s_inv, f) = (&self.s_inv[..n], &self.f[..n]);
        let (t_inv, j) = (&self.t_inv[..n], &self.j[..n]);
        let (left, right) = (c, n - 1 - c);
        let both = left.min(right);
        let (mut xl, mut xr) = (xm, xm);
        for k in 1..=both {
            let (l, r) = (c - k, c + k);
            xl = sub(mv(&s_inv[l], x[l]), mv(&f[l], xl));
            x[l] = xl;
            xr = sub(mv(&t_inv[r], x[r]), mv(&j[r], xr));
            x[r] = xr;
        }
        for l in (0..c - both).rev() {
            xl = sub(mv(&s_inv[l], x[l]), mv(&f[l], xl));
            x[l] = xl;
        }
        for r in c + both + 1..n {
            xr = sub(mv(&t_inv[r], x[r]), mv(&j[r], xr));
            x[r] = xr;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::banded::LdlBand;

    /// A block-tridiagonal SPD matrix like a beam's effective stiffness.
    fn beam_like(nodes: usize, shift: f64) -> SymBand {
        let mut a = SymBand::zeros(2 * nodes, 3);
        let ke = crate::fem::beam::bending_stiffness(1.0, 0.5);
        let me = crate::fem::beam::consistent_mass(1.0, 0.5);
        for e in 0..nodes - 1 {
            let d = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
            for p in 0..4 {
                for q in 0..=p {
                    a.add(d[p], d[q], ke[p][q] + shift * me[p][q]);
                }
            }
        }
        a.constrain(0);
        a.constrain(1);
        a
    }

    #[test]
    fn matches_banded_ldl_solve() {
        for nodes in [2, 3, 4, 5, 10, 11] {
            let a = beam_like(nodes, 100.0);
            let b: Vec<f64> = (0..2 * nodes).map(|i| (i as f64 * 0.7).cos()).collect();
            let mut x1 = b.clone();
            LdlBand::new(&a).unwrap().solve_in_place(&mut x1);
            let mut x2 = b.clone();
            TwoEndedFactor::new(&a).unwrap().solve_in_place(&mut x2);
            let scale = x1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (p, q) in x1.iter().zip(&x2) {
                // Two orderings of the same well-conditioned elimination: round-off only.
                assert!((p - q).abs() < 1e-10 * scale, "{nodes}: {p} vs {q}");
            }
        }
    }

    /// The solve with both forward chains run over every node, as written before the chains
    /// skipped unloaded ends: the reference for the skipping (indexed as the solver is).
    #[allow(clippy::needless_range_loop)]
    fn full_chains(f: &TwoEndedFactor, x: &mut [f64]) {
        let (n, c) = (f.nodes, f.c);
        let (x, _) = x[..2 * n].as_chunks_mut::<2>();
        let sub = |b: [f64; 2], t: [f64; 2]| [b[0] - t[0], b[1] - t[1]];
        let mut yl = x[0];
        for l in 1..c {
            yl = sub(x[l], mv(&f.g[l], yl));
            x[l] = yl;
        }
        let mut yr = x[n - 1];
        for r in (c + 1..n - 1).rev() {
            yr = sub(x[r], mv(&f.h[r], yr));
            x[r] = yr;
        }
        let mut b = x[c];
        if c > 0 {
            b = sub(b, mv(&f.g[c], x[c - 1]));
        }
        if c + 1 < n {
            b = sub(b, mv(&f.h[c], x[c + 1]));
        }
        x[c] = mv(&f.mid_inv, b);
        for l in (0..c).rev() {
            x[l] = sub(mv(&f.s_inv[l], x[l]), mv(&f.f[l], x[l + 1]));
        }
        for r in c + 1..n {
            x[r] = sub(mv(&f.t_inv[r], x[r]), mv(&f.j[r], x[r - 1]));
        }
    }

    /// Right-hand sides with zero ends (a load's response, an influence column) solve to the
    /// same numbers bit for bit as with the chains over every node: loads on one side of the
    /// middle, on both, at the ends, at the middle, a single entry at every DOF, negative
    /// zeros, and none.
    #[test]
    fn chains_skip_unloaded_ends_bit_for_bit() {
        for nodes in [1, 2, 3, 4, 5, 10, 11, 40] {
            let a = beam_like(nodes.max(2), 100.0);
            let f = TwoEndedFactor::new(&a).unwrap();
            let n = 2 * f.nodes;
            let mut cases: Vec<Vec<f64>> = (0..n)
                .map(|d| {
                    let mut b = vec![0.0; n];
                    b[d] = 1.0 + d as f64;
                    b
                })
                .collect();
            let span = |lo: usize, hi: usize| -> Vec<f64> {
                (0..n)
                    .map(|i| {
                        if (lo..hi).contains(&i) {
                            (i as f64).sin() + 2.0
                        } else {
                            0.0
                        }
                    })
                    .collect()
            };
            cases.push(span(0, n));
            cases.push(span(n / 4, n / 3 + 1));
            cases.push(span(n / 2, n));
            cases.push(span(n / 3, 2 * n / 3 + 1));
            cases.push(vec![0.0; n]);
            let mut neg = span(n / 2, n / 2 + 2);
            neg[0] = -0.0;
            neg[n - 1] = -0.0;
            cases.push(neg);
            for b in cases {
                let (mut x1, mut x2) = (b.clone(), b.clone());
                f.solve_in_place(&mut x1);
                full_chains(&f, &mut x2);
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&x1), bits(&x2), "{nodes} nodes, rhs {b:?}");
                // Told where the loads are, or a wider range, instead of searching.
                let loaded: Vec<usize> = (0..n).filter(|&i| b[i].to_bits() != 0).collect();
                let lo = loaded.first().map_or(0, |d| d / 2);
                let hi = loaded.last().map_or(0, |d| d / 2);
                for (lo, hi) in [(lo, hi), (lo.saturating_sub(2), (hi + 3).min(f.nodes - 1))] {
                    let mut x3 = b.clone();
                    f.solve_loaded(&mut x3, lo, hi);
                    assert_eq!(
                        bits(&x3),
                        bits(&x2),
                        "{nodes} nodes, {lo}..={hi}, rhs {b:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn inertia_matches_banded_ldl() {
        for shift in [100.0, -50.0, -500.0, -5000.0] {
            let a = beam_like(12, shift);
            let n1 = LdlBand::new(&a).unwrap().negative_pivots();
            let n2 = TwoEndedFactor::new(&a).unwrap().negative_eigenvalues();
            assert_eq!(n1, n2, "shift {shift}");
        }
    }
}
