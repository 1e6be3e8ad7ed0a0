//! Sparse LU for the implicit solvers, for Jacobians that are neither small
//! nor banded (a hub junction: one row and one column full, the rest
//! diagonal).
//!
//! [`Symbolic::analyse`] runs once per integration on the Jacobian's
//! structure: a minimum-degree ordering of the symmetrised pattern (ties
//! broken by index, so the order is a function of the pattern alone), the
//! fill and work it predicts, and the pattern of `A = s I - J` by columns in
//! that order. [`SparseLu`] factors `A` left-looking (Gilbert and Peierls:
//! each column is a sparse triangular solve whose pattern comes from a
//! depth-first search) with threshold partial pivoting that prefers the
//! diagonal; later factorisations reuse the pivot sequence and the patterns
//! of `L` and `U` and only recompute numbers, unless a pivot has become too
//! small, when the column order is factored afresh with pivoting. The work
//! is that of the fill: a hub eliminated last factors in `O(n)`.
//!
//! No allocation after the first factorisation (a fresh pivoting may grow
//! the storage of `L` and `U`). This file must not use any external crate,
//! `crate::` path or `unsafe`: it is pasted verbatim into generated code.

use super::lu::Scalar;
use std::collections::BTreeSet;

/// No row or step.
const NONE: usize = usize::MAX;
/// A column's diagonal is taken as pivot while it is at least this fraction
/// of the column's largest candidate.
const PIVOT_TOL: f64 = 0.01;
/// A reused pivot is kept while it is at least this fraction of its
/// column's largest entry below it; else the matrix is pivoted afresh.
const REUSE_TOL: f64 = 1e-3;

/// The structure of `A = s I - J` for a sparse factorisation, and the
/// fill-reducing column order.
///
/// Invariants: `order` is a permutation of `0..n` (step `k` eliminates
/// column `order[k]`); column `k` of `A` in that order has the rows
/// `rows[start[k]..start[k + 1]]` (original indices, the diagonal among
/// them at `diag[k]`); Jacobian entry `p` of the pattern given to
/// [`Symbolic::analyse`] goes to slot `slot[p]` of `A`.
#[derive(Debug, Clone)]
pub struct Symbolic {
    n: usize,
    order: Vec<usize>,
    start: Vec<usize>,
    rows: Vec<usize>,
    slot: Vec<usize>,
    diag: Vec<usize>,
    /// Entries of `L` (below the diagonal) predicted by the ordering.
    pub fill: usize,
    /// Multiply-adds of one factorisation predicted by the ordering.
    pub work: f64,
}

impl Symbolic {
    /// Analyses the `n * n` pattern `positions` (`(row, col)`, each once, in
    /// the order of the values the solver will pass). `None` when the
    /// predicted fill exceeds `max_fill` entries (the ordering stops there).
    pub fn analyse(n: usize, positions: &[(usize, usize)], max_fill: usize) -> Option<Symbolic> {
        let mut neighbours: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n];
        for &(i, j) in positions {
            if i != j && i < n && j < n {
                neighbours[i].insert(j);
                neighbours[j].insert(i);
            }
        }
        let (order, fill, work) = min_degree(neighbours, max_fill)?;
        // The columns of A in elimination order, with the diagonal.
        let mut step_of = vec![0; n];
        for (k, &c) in order.iter().enumerate() {
            step_of[c] = k;
        }
        let mut count = vec![1usize; n];
        for &(i, j) in positions {
            if i != j && i < n && j < n {
                count[step_of[j]] += 1;
            }
        }
        let mut start = vec![0; n + 1];
        for k in 0..n {
            start[k + 1] = start[k] + count[k];
        }
        let mut next = start.clone();
        let mut rows = vec![0; start[n]];
        let mut diag = vec![0; n];
        for k in 0..n {
            diag[k] = next[k];
            rows[next[k]] = order[k];
            next[k] += 1;
        }
        let mut slot = vec![0; positions.len()];
        for (p, &(i, j)) in positions.iter().enumerate() {
            if i >= n || j >= n {
                slot[p] = NONE;
            } else if i == j {
                slot[p] = diag[step_of[j]];
            } else {
                let k = step_of[j];
                slot[p] = next[k];
                rows[next[k]] = i;
                next[k] += 1;
            }
        }
        Some(Symbolic {
            n,
            order,
            start,
            rows,
            slot,
            diag,
            fill,
            work,
        })
    }

    /// The elimination order: step `k` eliminates column `order()[k]`.
    pub fn order(&self) -> &[usize] {
        &self.order
    }
}

/// Minimum-degree elimination order of the graph `neighbours` (symmetric,
/// without self-loops): repeatedly the node of least degree (the smallest
/// index among equals), its neighbours then joined into a clique. Gives the
/// order, the fill (entries of `L`) and the work, or `None` past `max_fill`.
fn min_degree(
    mut neighbours: Vec<BTreeSet<usize>>,
    max_fill: usize,
) -> Option<(Vec<usize>, usize, f64)> {
    let n = neighbours.len();
    let mut queue: BTreeSet<(usize, usize)> = (0..n).map(|v| (neighbours[v].len(), v)).collect();
    let mut order = Vec::with_capacity(n);
    let (mut fill, mut work) = (0usize, 0.0f64);
    let mut clique = Vec::new();
    while let Some((_, v)) = queue.pop_first() {
        order.push(v);
        clique.clear();
        clique.extend(std::mem::take(&mut neighbours[v]));
        fill += clique.len();
        work += (clique.len() * clique.len()) as f64;
        if fill > max_fill {
            return None;
        }
        for &a in &clique {
            queue.remove(&(neighbours[a].len(), a));
            neighbours[a].remove(&v);
            for &b in &clique {
                if b != a {
                    neighbours[a].insert(b);
                }
            }
            queue.insert((neighbours[a].len(), a));
        }
    }
    Some((order, fill, work))
}

/// A sparse LU factorisation `P A Q = L U` of `A = s I - J` for one
/// [`Symbolic`] structure, real or complex.
///
/// Invariants after a successful factorisation: step `k` eliminated column
/// `order[k]` with pivot row `prow[k]` (`pinv[prow[k]] == k`); column `k`
/// of `L` (unit diagonal, not stored) has the rows `l_rows[l_start[k]..
/// l_start[k + 1]]` (original indices, pivoted later); column `k` of `U`
/// has the earlier steps `u_steps[u_start[k]..u_start[k + 1]]` in an order
/// in which every step comes after those it depends on, and `u_diag[k]`.
#[derive(Debug, Clone)]
pub struct SparseLu<T: Scalar> {
    sym: Symbolic,
    a: Vec<T>,
    factored: bool,
    prow: Vec<usize>,
    pinv: Vec<usize>,
    l_start: Vec<usize>,
    l_rows: Vec<usize>,
    l_vals: Vec<T>,
    u_start: Vec<usize>,
    u_steps: Vec<usize>,
    u_vals: Vec<T>,
    u_diag: Vec<T>,
    /// Dense work vector by original row, zero between uses.
    x: Vec<T>,
    /// Depth-first search: visit marks, the stack and the output.
    mark: Vec<usize>,
    stack: Vec<(usize, usize)>,
    reach: Vec<usize>,
}

impl<T: Scalar> SparseLu<T> {
    /// Storage for the structure `sym`.
    pub fn new(sym: &Symbolic) -> Self {
        let n = sym.n;
        let nnz = sym.fill + n;
        SparseLu {
            sym: sym.clone(),
            a: vec![T::ZERO; sym.rows.len()],
            factored: false,
            prow: vec![NONE; n],
            pinv: vec![NONE; n],
            l_start: vec![0; n + 1],
            l_rows: Vec::with_capacity(nnz),
            l_vals: Vec::with_capacity(nnz),
            u_start: vec![0; n + 1],
            u_steps: Vec::with_capacity(nnz),
            u_vals: Vec::with_capacity(nnz),
            u_diag: vec![T::ZERO; n],
            x: vec![T::ZERO; n],
            mark: vec![NONE; n],
            stack: Vec::with_capacity(n),
            reach: Vec::with_capacity(n),
        }
    }

    /// Sets `A = shift I - J` from the Jacobian's `values` (in the order of
    /// the pattern given to [`Symbolic::analyse`]).
    pub fn load(&mut self, shift: T, values: &[f64]) {
        self.a.iter_mut().for_each(|v| *v = T::ZERO);
        for (p, &v) in values.iter().enumerate() {
            let s = self.sym.slot[p];
            if s != NONE {
                self.a[s] = self.a[s] - T::real(v);
            }
        }
        for k in 0..self.sym.n {
            let d = self.sym.diag[k];
            self.a[d] = self.a[d] + shift;
        }
    }

    /// Factors the loaded matrix; `Err(k)` when no usable pivot is left at
    /// step `k` (singular to working precision).
    pub fn factor(&mut self) -> Result<(), usize> {
        if self.factored && self.refactor() {
            return Ok(());
        }
        self.factored = false;
        self.pivoting_factor()?;
        self.factored = true;
        Ok(())
    }

    /// The numbers of a factorisation with the last pivots and patterns;
    /// `false` (and `x` cleared) when a pivot is zero, not finite or too small.
    fn refactor(&mut self) -> bool {
        let n = self.sym.n;
        for k in 0..n {
            self.scatter(k);
            for idx in self.u_start[k]..self.u_start[k + 1] {
                let j = self.u_steps[idx];
                let xj = self.x[self.prow[j]];
                self.u_vals[idx] = xj;
                self.eliminate(j, xj);
            }
            let pivot = self.x[self.prow[k]];
            let below = self.l_rows[self.l_start[k]..self.l_start[k + 1]]
                .iter()
                .map(|&i| self.x[i].size())
                .fold(0.0, f64::max);
            let size = pivot.size();
            if size == 0.0 || !size.is_finite() || size < REUSE_TOL * below {
                self.clear_column(k);
                return false;
            }
            self.u_diag[k] = pivot;
            let inv = pivot.recip();
            for idx in self.l_start[k]..self.l_start[k + 1] {
                let i = self.l_rows[idx];
                self.l_vals[idx] = self.x[i] * inv;
                self.x[i] = T::ZERO;
            }
            self.clear_column(k);
        }
        true
    }

    /// Factors with threshold partial pivoting, building the patterns.
    fn pivoting_factor(&mut self) -> Result<(), usize> {
        let n = self.sym.n;
        self.pinv.iter_mut().for_each(|p| *p = NONE);
        self.mark.iter_mut().for_each(|m| *m = NONE);
        self.l_rows.clear();
        self.l_vals.clear();
        self.u_steps.clear();
        self.u_vals.clear();
        for k in 0..n {
            self.l_start[k] = self.l_rows.len();
            self.u_start[k] = self.u_steps.len();
            self.find_reach(k);
            self.scatter(k);
            // `reach` is in reverse topological order: pivoted rows are
            // eliminated from the last found to the first.
            for r in (0..self.reach.len()).rev() {
                let row = self.reach[r];
                let j = self.pinv[row];
                if j != NONE {
                    let xj = self.x[row];
                    self.u_steps.push(j);
                    self.u_vals.push(xj);
                    self.eliminate(j, xj);
                    self.x[row] = T::ZERO;
                }
            }
            let diagonal = self.sym.order[k];
            let (mut best, mut best_size) = (NONE, 0.0);
            let mut diag_size = -1.0;
            for &row in &self.reach {
                if self.pinv[row] == NONE {
                    let size = self.x[row].size();
                    if row == diagonal {
                        diag_size = size;
                    }
                    if best == NONE || size > best_size {
                        best = row;
                        best_size = size;
                    }
                }
            }
            if best == NONE || best_size == 0.0 || !best_size.is_finite() {
                self.clear_reach();
                return Err(k);
            }
            if diag_size >= PIVOT_TOL * best_size && diag_size > 0.0 {
                best = diagonal;
            }
            let pivot = self.x[best];
            self.pinv[best] = k;
            self.prow[k] = best;
            self.u_diag[k] = pivot;
            let inv = pivot.recip();
            for r in 0..self.reach.len() {
                let row = self.reach[r];
                if self.pinv[row] == NONE {
                    self.l_rows.push(row);
                    self.l_vals.push(self.x[row] * inv);
                }
            }
            self.clear_reach();
        }
        self.l_start[n] = self.l_rows.len();
        self.u_start[n] = self.u_steps.len();
        Ok(())
    }

    /// The rows reached from column `k` of `A` through the columns of `L`
    /// found so far, in reverse topological order (depth-first postorder).
    fn find_reach(&mut self, k: usize) {
        self.reach.clear();
        for p in self.sym.start[k]..self.sym.start[k + 1] {
            let root = self.sym.rows[p];
            if self.mark[root] == k {
                continue;
            }
            self.mark[root] = k;
            self.stack.push((root, 0));
            while let Some(&(row, next)) = self.stack.last() {
                let j = self.pinv[row];
                let (lo, hi) = if j == NONE {
                    (0, 0)
                } else {
                    (self.l_start[j], self.l_start[j + 1])
                };
                let mut child = lo + next;
                while child < hi && self.mark[self.l_rows[child]] == k {
                    child += 1;
                }
                if child < hi {
                    let c = self.l_rows[child];
                    self.mark[c] = k;
                    if let Some(top) = self.stack.last_mut() {
                        top.1 = child + 1 - lo;
                    }
                    self.stack.push((c, 0));
                } else {
                    self.stack.pop();
                    self.reach.push(row);
                }
            }
        }
    }

    /// `x = A(:, k)` (by original row; `x` is zero on entry, and a row
    /// given twice adds up).
    fn scatter(&mut self, k: usize) {
        for p in self.sym.start[k]..self.sym.start[k + 1] {
            let row = self.sym.rows[p];
            self.x[row] = self.x[row] + self.a[p];
        }
    }

    /// `x -= L(:, j) * xj`.
    fn eliminate(&mut self, j: usize, xj: T) {
        if xj != T::ZERO {
            for idx in self.l_start[j]..self.l_start[j + 1] {
                let i = self.l_rows[idx];
                self.x[i] = self.x[i] - self.l_vals[idx] * xj;
            }
        }
    }

    /// Zeroes `x` on the rows of column `k` of `A`, `L` and `U` and its pivot.
    fn clear_column(&mut self, k: usize) {
        for p in self.sym.start[k]..self.sym.start[k + 1] {
            self.x[self.sym.rows[p]] = T::ZERO;
        }
        for idx in self.l_start[k]..self.l_start[k + 1] {
            self.x[self.l_rows[idx]] = T::ZERO;
        }
        for idx in self.u_start[k]..self.u_start[k + 1] {
            self.x[self.prow[self.u_steps[idx]]] = T::ZERO;
        }
        self.x[self.prow[k]] = T::ZERO;
    }

    /// Zeroes `x` on the rows of the last reach.
    fn clear_reach(&mut self) {
        for r in 0..self.reach.len() {
            let row = self.reach[r];
            self.x[row] = T::ZERO;
        }
    }

    /// Solves `A x = b` in place. Requires a successful `factor`.
    pub fn solve(&mut self, b: &mut [T]) {
        let n = self.sym.n;
        let w = &mut self.x;
        w.copy_from_slice(b);
        for j in 0..n {
            let xj = w[self.prow[j]];
            if xj != T::ZERO {
                for idx in self.l_start[j]..self.l_start[j + 1] {
                    let i = self.l_rows[idx];
                    w[i] = w[i] - self.l_vals[idx] * xj;
                }
            }
        }
        // z_k (step order) in b, then the backward solve by columns of U.
        for k in 0..n {
            b[k] = w[self.prow[k]];
        }
        for k in (0..n).rev() {
            let zk = b[k] / self.u_diag[k];
            b[k] = zk;
            if zk != T::ZERO {
                for idx in self.u_start[k]..self.u_start[k + 1] {
                    let j = self.u_steps[idx];
                    b[j] = b[j] - self.u_vals[idx] * zk;
                }
            }
        }
        for k in 0..n {
            w[self.sym.order[k]] = b[k];
        }
        b.copy_from_slice(w);
        w.iter_mut().for_each(|v| *v = T::ZERO);
    }
}
