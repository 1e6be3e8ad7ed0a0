//! The linear algebra of the implicit solvers (`bgc::runtime::lu`,
//! `bgc::runtime::solver::{sparse, linear}`): the sparse LU against the dense one on random
//! patterns (real and complex, with zero diagonals that need pivoting, and
//! refactorisations whose old pivots go bad), the fill of a hub, and the
//! choice of structure.

use bgc::runtime::lu::{Complex, DenseLu, Scalar};
use bgc::runtime::solver::linear::{band_pays, Structure};
use bgc::runtime::solver::sparse::{SparseLu, Symbolic};
use bgc::runtime::solver::OdeSystem;

/// A deterministic pseudo-random sequence in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() * n as f64) as usize % n
    }
}

/// A random pattern of about `per_row` entries per row, each position once;
/// the diagonal is left out of a few rows (their pivot must come from
/// elsewhere).
fn pattern(n: usize, per_row: usize, rng: &mut Lcg) -> Vec<(usize, usize)> {
    let mut seen = std::collections::BTreeSet::new();
    for i in 0..n {
        if i % 7 != 3 {
            seen.insert((i, i));
        }
        for _ in 0..per_row {
            seen.insert((i, rng.below(n)));
        }
        // Keep the matrix structurally nonsingular: a permuted diagonal.
        seen.insert((i, (i * 7 + 1) % n));
    }
    seen.into_iter().collect()
}

/// `shift I - J` as a dense row-major matrix.
fn dense<T: Scalar>(n: usize, pos: &[(usize, usize)], vals: &[f64], shift: T) -> Vec<T> {
    let mut a = vec![T::ZERO; n * n];
    for (&(i, j), &v) in pos.iter().zip(vals) {
        a[i * n + j] = a[i * n + j] - T::real(v);
    }
    for i in 0..n {
        a[i * n + i] = a[i * n + i] + shift;
    }
    a
}

fn max_diff<T: Scalar>(a: &[T], b: &[T]) -> f64 {
    let scale = b.iter().map(|v| v.size()).fold(1e-300, f64::max);
    a.iter()
        .zip(b)
        .map(|(&x, &y)| (x - y).size())
        .fold(0.0, f64::max)
        / scale
}

/// Factors and solves with the sparse LU and with the dense one.
fn compare<T: Scalar>(
    lu: &mut SparseLu<T>,
    n: usize,
    pos: &[(usize, usize)],
    vals: &[f64],
    shift: T,
    b: &[T],
) -> f64 {
    lu.load(shift, vals);
    lu.factor().expect("nonsingular");
    let mut x = b.to_vec();
    lu.solve(&mut x);
    let mut d = DenseLu::new(n);
    d.a_mut().copy_from_slice(&dense(n, pos, vals, shift));
    d.factor().expect("nonsingular");
    let mut y = b.to_vec();
    d.solve(&mut y);
    max_diff(&x, &y)
}

#[test]
fn sparse_lu_agrees_with_dense_on_random_patterns() {
    let mut rng = Lcg(7);
    for (n, per_row) in [(1, 0), (2, 1), (9, 2), (40, 2), (120, 3), (200, 1)] {
        let pos = pattern(n, per_row, &mut rng);
        let sym = Symbolic::analyse(n, &pos, usize::MAX).expect("fits");
        let mut real = SparseLu::<f64>::new(&sym);
        let mut complex = SparseLu::<Complex>::new(&sym);
        for round in 0..4 {
            let vals: Vec<f64> = pos.iter().map(|_| 4.0 * rng.next() - 2.0).collect();
            let b: Vec<f64> = (0..n).map(|_| rng.next() - 0.5).collect();
            // Small shifts (large steps) make the diagonal weak.
            let shift = [1e-3, 0.3, 10.0, 0.0][round];
            let e = compare(&mut real, n, &pos, &vals, shift, &b);
            assert!(e < 1e-8, "n = {n}, round {round}: real error {e:e}");
            let bc: Vec<Complex> = b.iter().map(|&v| Complex::new(v, -v)).collect();
            let e = compare(&mut complex, n, &pos, &vals, Complex::new(shift, 1.5), &bc);
            assert!(e < 1e-8, "n = {n}, round {round}: complex error {e:e}");
        }
    }
}

#[test]
fn a_refactorisation_whose_pivot_goes_bad_pivots_afresh() {
    // [[a, 1], [1, 1]]: the diagonal pivot a is fine at first, then tiny.
    let pos = [(0, 0), (0, 1), (1, 0), (1, 1)];
    let sym = Symbolic::analyse(2, &pos, usize::MAX).unwrap();
    let mut lu = SparseLu::<f64>::new(&sym);
    let b = [1.0, 2.0];
    for a in [-4.0, -1e-14, -3.0, -1e-300] {
        let vals = [a, -1.0, -1.0, -1.0];
        let e = compare(&mut lu, 2, &pos, &vals, 0.0, &b);
        assert!(e < 1e-12, "a = {a:e}: error {e:e}");
    }
    // Singular: both rows equal.
    lu.load(0.0, &[-1.0, -1.0, -1.0, -1.0]);
    assert!(lu.factor().is_err());
}

#[test]
fn a_hub_fills_nothing_and_is_eliminated_late() {
    // Row and column 0 full, the rest diagonal: an arrow.
    let n = 10_000;
    let mut pos = vec![(0, 0)];
    for i in 1..n {
        pos.extend([(0, i), (i, 0), (i, i)]);
    }
    let sym = Symbolic::analyse(n, &pos, 10 * n).expect("fits");
    assert_eq!(sym.fill, n - 1, "each leaf's column of L has the hub only");
    let hub_step = sym.order().iter().position(|&c| c == 0).unwrap();
    assert!(
        hub_step >= n - 2,
        "the hub is eliminated last (or with the last leaf)"
    );
    assert!(sym.work <= n as f64);
    let mut lu = SparseLu::<f64>::new(&sym);
    let vals: Vec<f64> = pos
        .iter()
        .map(|&(i, j)| if i == j { -2.0 } else { 1.0 / n as f64 })
        .collect();
    lu.load(0.0, &vals);
    lu.factor().unwrap();
    // Check the residual of the solve directly (no dense matrix at this size).
    let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
    let mut x = b.clone();
    lu.solve(&mut x);
    let mut r = b.clone();
    for (&(i, j), &v) in pos.iter().zip(&vals) {
        r[i] += v * x[j];
    }
    let worst = r.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(worst < 1e-12, "residual {worst:e}");
}

#[test]
fn the_ordering_gives_up_past_its_fill_budget() {
    // A dense pattern fills n (n - 1) / 2 entries.
    let n = 30;
    let pos: Vec<(usize, usize)> = (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).collect();
    assert!(Symbolic::analyse(n, &pos, 100).is_none());
    assert_eq!(
        Symbolic::analyse(n, &pos, usize::MAX).unwrap().fill,
        n * (n - 1) / 2
    );
}

/// A system of `n` states with a given pattern and band, for the choice of
/// structure.
struct Shape {
    n: usize,
    band: Option<(usize, usize)>,
    pattern: Vec<(usize, usize)>,
}

impl OdeSystem for Shape {
    fn n_states(&self) -> usize {
        self.n
    }
    fn n_switches(&self) -> usize {
        0
    }
    fn rhs(&mut self, _t: f64, _x: &[f64], _m: &[i8], dx: &mut [f64]) {
        dx.iter_mut().for_each(|v| *v = 0.0);
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], _m: &[i8], jac: &mut [f64]) {
        jac.iter_mut().for_each(|v| *v = 0.0);
    }
    fn switches(&mut self, _t: f64, _x: &[f64], _g: &mut [f64]) {}
    fn time_events(&self) -> &[f64] {
        &[]
    }
    fn bandwidth(&self) -> Option<(usize, usize)> {
        self.band
    }
    fn sparsity(&self) -> Option<&[(usize, usize)]> {
        (!self.pattern.is_empty()).then_some(&self.pattern[..])
    }
}

#[test]
fn the_structure_follows_the_pattern() {
    let arrow = |n: usize| -> Vec<(usize, usize)> {
        (1..n)
            .flat_map(|i| [(0, i), (i, 0), (i, i)])
            .chain([(0, 0)])
            .collect()
    };
    let full = |n: usize| -> Vec<(usize, usize)> {
        (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).collect()
    };
    let of = |n, band, pattern| Structure::of(&Shape { n, band, pattern });
    assert!(matches!(of(50, None, arrow(50)), Ok(Structure::Dense)));
    assert!(matches!(
        of(5000, Some((2, 2)), Vec::new()),
        Ok(Structure::Band { ml: 2, mu: 2 })
    ));
    assert!(matches!(
        of(5000, None, arrow(5000)),
        Ok(Structure::Sparse(_))
    ));
    assert!(matches!(of(300, None, full(300)), Ok(Structure::Dense)));
    assert!(matches!(of(3000, None, Vec::new()), Err(e) if e.n == 3000));
    assert!(band_pays(16, 1, 2) && !band_pays(15, 0, 0) && !band_pays(100, 20, 5));
}
