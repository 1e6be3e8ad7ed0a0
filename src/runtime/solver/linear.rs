//! The linear algebra of the implicit solvers, chosen once per integration
//! from the structure of the Jacobian ([`Structure::of`]): dense for small
//! systems, banded when the system says a band pays ([`band_pays`]), sparse
//! (`sparse.rs`) when the ordering predicts little fill, dense again up to
//! [`DENSE_MAX`] states, and nothing (the integration is refused) beyond.
//!
//! [`Jacobian`] holds the Jacobian in the layout of the structure;
//! [`Factor`] factors `shift I - J` for a real (`f64`) or complex shift and
//! solves with it. Radau5 and Rodas4 use only these two types, so they
//! integrate the same way on every structure. No allocation after `new`
//! (but see `sparse.rs` on a fresh pivoting). This file must not use any
//! external crate, `crate::` path or `unsafe`: it is pasted verbatim into
//! generated code.

use super::lu::{BandLu, DenseLu, Scalar};
use super::sparse::{SparseLu, Symbolic};
use super::{Eval, OdeSystem};

/// Systems of at most this many states use the dense factorisation
/// whatever their structure (it is then the cheapest).
pub const SMALL: usize = 64;
/// The most states of a dense factorisation (Radau5 keeps three `n * n`
/// matrices: 96 MB and about a second per factorisation at 2000).
pub const DENSE_MAX: usize = 2000;
/// The most entries of `L` a sparse factorisation may have.
pub const MAX_FILL: usize = 20_000_000;

/// Whether the banded factorisation pays for `n` states and bandwidths
/// `(ml, mu)`: at least 16 states and a band at most a quarter of them
/// wide. bgc's compiled models and emitted code both decide with it.
pub fn band_pays(n: usize, ml: usize, mu: usize) -> bool {
    n >= 16 && 4 * (ml + mu + 1) <= n
}

/// How the Jacobian is stored and factored.
#[derive(Debug, Clone)]
pub enum Structure {
    /// Row-major `n * n`.
    Dense,
    /// `ml` sub- and `mu` super-diagonals.
    Band {
        /// Sub-diagonals.
        ml: usize,
        /// Super-diagonals.
        mu: usize,
    },
    /// The system's sparsity pattern, analysed.
    Sparse(Symbolic),
}

/// No factorisation fits the system: it has `n` states, its Jacobian is not
/// banded, and a sparse one would fill beyond [`MAX_FILL`] (or the system
/// gives no sparsity pattern).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooLarge {
    /// The number of states.
    pub n: usize,
}

impl Structure {
    /// `dense`, `banded` or `sparse`.
    pub fn name(&self) -> &'static str {
        match self {
            Structure::Dense => "dense",
            Structure::Band { .. } => "banded",
            Structure::Sparse(_) => "sparse",
        }
    }

    /// The structure for `sys`: its band when it gives one; dense when it is
    /// small; sparse when its pattern orders with less than an eighth of the
    /// dense work (or when dense is too large); else dense up to
    /// [`DENSE_MAX`] states.
    pub fn of<S: OdeSystem + ?Sized>(sys: &S) -> Result<Structure, TooLarge> {
        let n = sys.n_states();
        if let Some((ml, mu)) = sys.bandwidth() {
            return Ok(Structure::Band { ml, mu });
        }
        if n <= SMALL {
            return Ok(Structure::Dense);
        }
        let symbolic = sys
            .sparsity()
            .and_then(|pattern| Symbolic::analyse(n, pattern, MAX_FILL));
        if let Some(sym) = symbolic {
            let dense_work = (n as f64).powi(3) / 3.0;
            if n > DENSE_MAX || 8.0 * sym.work < dense_work {
                return Ok(Structure::Sparse(sym));
            }
        }
        if n <= DENSE_MAX {
            Ok(Structure::Dense)
        } else {
            Err(TooLarge { n })
        }
    }
}

/// The Jacobian at one point, in the layout of a [`Structure`].
#[derive(Debug, Clone)]
pub struct Jacobian {
    n: usize,
    layout: Layout,
    values: Vec<f64>,
    /// The other side's Jacobian of a Filippov blend (empty without
    /// switching functions).
    blend: Vec<f64>,
    /// Scratch of the banded finite differences.
    y: Vec<f64>,
    fy: Vec<f64>,
}

#[derive(Debug, Clone)]
enum Layout {
    Dense,
    Band {
        ml: usize,
        mu: usize,
    },
    /// The place of each diagonal entry among the values, where the
    /// pattern has one (for [`Jacobian::fastest_decay`]).
    Sparse {
        diagonal: Vec<usize>,
    },
}

impl Jacobian {
    /// Storage for the Jacobian of `sys` in the layout of `structure`.
    pub fn new<S: OdeSystem + ?Sized>(sys: &S, structure: &Structure) -> Self {
        let n = sys.n_states();
        let ns = sys.n_switches();
        match structure {
            Structure::Dense => Jacobian::with(n, ns, Layout::Dense, n * n),
            Structure::Band { ml, mu } => {
                let mut jac =
                    Jacobian::with(n, ns, Layout::Band { ml: *ml, mu: *mu }, n * (ml + mu + 1));
                jac.y = vec![0.0; n];
                jac.fy = vec![0.0; n];
                jac
            }
            Structure::Sparse(_) => {
                Jacobian::sparse(sys).unwrap_or_else(|| Jacobian::with(n, ns, Layout::Dense, n * n))
            }
        }
    }

    /// Storage for the Jacobian of `sys` at its sparsity pattern, if it has one.
    pub fn sparse<S: OdeSystem + ?Sized>(sys: &S) -> Option<Self> {
        let pattern = sys.sparsity()?;
        let diagonal = (0..pattern.len())
            .filter(|&k| pattern[k].0 == pattern[k].1)
            .collect();
        Some(Jacobian::with(
            sys.n_states(),
            sys.n_switches(),
            Layout::Sparse { diagonal },
            pattern.len(),
        ))
    }

    fn with(n: usize, ns: usize, layout: Layout, len: usize) -> Self {
        Jacobian {
            n,
            layout,
            values: vec![0.0; len],
            blend: vec![0.0; if ns == 0 { 0 } else { len }],
            y: Vec::new(),
            fy: Vec::new(),
        }
    }

    /// Evaluates the Jacobian at `(t, x)` in the frozen modes of `ev`;
    /// `f0 = f(t, x)` (used by banded finite differences when the system
    /// gives no banded Jacobian). Non-finite entries become 0. A switching
    /// function in mode 0 gives the Filippov blend of its two sides'
    /// Jacobians, with the weight of the right-hand side (the first such
    /// function only; the others stay in mode 0).
    pub fn evaluate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        f0: &[f64],
    ) {
        let Some((k, w)) = ev.jacobian_blend(sys, t, x) else {
            self.evaluate_in(sys, ev, t, x, f0);
            return;
        };
        let lo = std::mem::take(&mut ev.filippov.lo[0]);
        let hi = std::mem::take(&mut ev.filippov.hi[0]);
        if w < 1.0 {
            ev.modes[k] = -1;
            self.evaluate_in(sys, ev, t, x, &lo);
        }
        if w > 0.0 {
            std::mem::swap(&mut self.values, &mut self.blend);
            ev.modes[k] = 1;
            self.evaluate_in(sys, ev, t, x, &hi);
            if w < 1.0 {
                for (v, b) in self.values.iter_mut().zip(&self.blend) {
                    *v = b + w * (*v - b);
                }
            }
        }
        ev.modes[k] = 0;
        ev.filippov.lo[0] = lo;
        ev.filippov.hi[0] = hi;
    }

    /// [`Jacobian::evaluate`] in the modes of `ev` as they stand.
    fn evaluate_in<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        ev: &mut Eval,
        t: f64,
        x: &[f64],
        f0: &[f64],
    ) {
        match self.layout {
            Layout::Dense => ev.jacobian(sys, t, x, &mut self.values),
            Layout::Band { ml, mu } => ev.jacobian_band(
                sys,
                t,
                x,
                ml,
                mu,
                f0,
                &mut self.values,
                &mut self.y,
                &mut self.fy,
            ),
            Layout::Sparse { .. } => ev.jacobian_sparse(sys, t, x, &mut self.values),
        }
    }

    /// The fastest rate at which a state relaxes on its own: the largest
    /// `-J_ii` over the diagonal (0 when none is negative). Unlike a bound
    /// of the spectral radius it does not count the coupling between
    /// states, which makes oscillations (imaginary eigenvalues, not stiff)
    /// as well as stiff modes; and it is the same in any units of the
    /// states (a diagonal scaling leaves the diagonal as it is).
    pub fn fastest_decay(&self) -> f64 {
        let n = self.n;
        let entry = |k: usize| -self.values[k];
        let fastest = match &self.layout {
            Layout::Dense => (0..n).map(|i| entry(i * n + i)).fold(0.0, f64::max),
            Layout::Band { ml, mu } => (0..n)
                .map(|i| entry(i * (ml + mu + 1) + ml))
                .fold(0.0, f64::max),
            Layout::Sparse { diagonal } => diagonal.iter().map(|&k| entry(k)).fold(0.0, f64::max),
        };
        fastest.max(0.0)
    }
}

/// A factorisation of `shift I - J` in the layout of a [`Structure`].
#[derive(Debug, Clone)]
pub struct Factor<T: Scalar> {
    n: usize,
    lu: Lu<T>,
}

#[derive(Debug, Clone)]
enum Lu<T: Scalar> {
    Dense(DenseLu<T>),
    Band(BandLu<T>, usize, usize),
    /// Boxed: its many vectors would make every `Factor` large.
    Sparse(Box<SparseLu<T>>),
}

impl<T: Scalar> Factor<T> {
    /// Storage for `n` states in the layout of `structure`.
    pub fn new(n: usize, structure: &Structure) -> Self {
        let lu = match structure {
            Structure::Dense => Lu::Dense(DenseLu::new(n)),
            Structure::Band { ml, mu } => Lu::Band(BandLu::new(n, *ml, *mu), *ml, *mu),
            Structure::Sparse(sym) => Lu::Sparse(Box::new(SparseLu::new(sym))),
        };
        Factor { n, lu }
    }

    /// Factors `shift I - J`; `Err(k)` when it is singular (step `k`).
    #[inline]
    pub fn factor(&mut self, shift: T, jac: &Jacobian) -> Result<(), usize> {
        let n = self.n;
        match &mut self.lu {
            Lu::Dense(lu) => {
                let a = lu.a_mut();
                for (dst, &j) in a.iter_mut().zip(&jac.values) {
                    *dst = T::real(-j);
                }
                for i in 0..n {
                    a[i * n + i] = a[i * n + i] + shift;
                }
                lu.factor()
            }
            Lu::Band(lu, ml, mu) => {
                let (ml, mu) = (*ml, *mu);
                let w = ml + mu + 1;
                lu.clear();
                for i in 0..n {
                    for j in i.saturating_sub(ml)..=(i + mu).min(n - 1) {
                        let v = T::real(-jac.values[i * w + (j + ml - i)]);
                        lu.set(i, j, if i == j { v + shift } else { v });
                    }
                }
                lu.factor()
            }
            Lu::Sparse(lu) => {
                lu.load(shift, &jac.values);
                lu.factor()
            }
        }
    }

    /// Solves `(shift I - J) z = b` in place. Requires a successful `factor`.
    #[inline]
    pub fn solve(&mut self, b: &mut [T]) {
        match &mut self.lu {
            Lu::Dense(lu) => lu.solve(b),
            Lu::Band(lu, _, _) => lu.solve(b),
            Lu::Sparse(lu) => lu.solve(b),
        }
    }
}
