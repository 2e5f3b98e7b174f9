//! Model U's hinge latch (docs/physics.md §10) and the mass matrix of the satellite with
//! what it carries rigidly (the cover separations of a flight, §11).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::{HINGES, Q0, Unfold, V0, W0};
use crate::kin::{self, set_v3, stack, v3};

/// A free hinge's column of the mass matrix: (its IPS, b_k, d_k).
type HingeColumn = (usize, Vector6<f64>, f64);

impl Unfold {
    /// The generalized mass matrix at the current geometry in its arrowhead blocks: the
    /// base block M_bb in (R0ᵀv0, ω0) with every pack (free or not) and the attached covers,
    /// and for each free hinge k its column b_k and diagonal d_k.
    fn mass_blocks(&self) -> (Matrix6<f64>, Vec<HingeColumn>) {
        let mut mbb = Matrix6::zeros();
        for i in 0..3 {
            mbb[(i, i)] = self.m0;
        }
        mbb.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.j0);
        let mut hinges = Vec::new();
        for (k, g) in self.geom.iter().enumerate() {
            let m = self.mk[k];
            let rx = kin::skew(&g.rho);
            let mut b = Matrix6::zeros();
            b.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * m));
            b.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-rx * m));
            b.fixed_view_mut::<3, 3>(3, 0).copy_from(&(rx * m));
            b.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(rx.transpose() * rx * m + g.j));
            mbb += b;
            if self.free(k) {
                let col = stack(&(g.xs * m), &(g.rho.cross(&g.xs) * m + g.j * Vector3::x()));
                hinges.push((k, col, m * g.xs.norm_squared() + g.j[(0, 0)]));
            }
        }
        self.covers
            .add_to(&Vector3::zeros(), &mut mbb, None::<&mut Vector6<f64>>);
        (mbb, hinges)
    }

    /// The 6×6 mass matrix of the satellite with its packs and attached covers held rigid,
    /// in (R0ᵀv0, ω0), at state y.
    pub(crate) fn rigid_mass_matrix(&mut self, y: &[f64]) -> Matrix6<f64> {
        self.geometry(y);
        self.mass_blocks().0
    }

    /// Hinge k reaches α = 0: lock it with the plastic impulse of docs/physics.md §10. The
    /// coupled model keeps every other generalized momentum (base and free hinges); the
    /// paper form integrates its own equations across α̈_k = −α̇_k δ(t − t_l).
    pub(super) fn latch_hinge(&mut self, _t: f64, y: &mut [f64], k: usize) {
        if !self.free(k) {
            return;
        }
        let n = self.n;
        self.geometry(y);
        let rate = y[HINGES + n + k];
        let q0 = kin::unit(y, Q0);
        let (du_b, dalpha): (Vector6<f64>, Vec<(usize, f64)>) = if self.paper {
            let g = &self.geom[k];
            let mut jua = self.j0;
            for gi in &self.geom {
                jua += gi.j;
            }
            let dw = jua.try_inverse().unwrap_or_else(Matrix3::zeros) * (g.j * Vector3::x()) * rate;
            let mua = self.m0 + self.mk.iter().sum::<f64>();
            let mut sum = -g.xs * self.mk[k] * rate;
            for (i, gi) in self.geom.iter().enumerate() {
                sum += dw.cross(&gi.rho) * self.mk[i];
            }
            (stack(&(-sum / mua), &dw), Vec::new())
        } else {
            let (mbb, hinges) = self.mass_blocks();
            let mut s = mbb;
            let mut b_k = Vector6::zeros();
            for (i, b, d) in &hinges {
                if *i == k {
                    b_k = *b;
                } else {
                    s -= b * b.transpose() / *d;
                }
            }
            let du_b = s
                .cholesky()
                .map_or_else(Vector6::zeros, |c| c.solve(&(b_k * rate)));
            let others = hinges
                .iter()
                .filter(|(i, _, _)| *i != k)
                .map(|(i, b, d)| (*i, -b.dot(&du_b) / d))
                .collect();
            (du_b, others)
        };
        let dv: Vector3<f64> = du_b.fixed_rows::<3>(0).into();
        let dw: Vector3<f64> = du_b.fixed_rows::<3>(3).into();
        set_v3(y, V0, &(v3(y, V0) + q0 * dv));
        set_v3(y, W0, &(v3(y, W0) + dw));
        for (i, d) in dalpha {
            y[HINGES + n + i] += d;
        }
        y[HINGES + k] = 0.0;
        y[HINGES + n + k] = 0.0;
        self.latched[k] = true;
        self.renumber();
    }
}
