//! Tests of the ODE solver core (`bgc::runtime::solver`): accuracy against exact
//! solutions for every method, stiff problems, events, time events, the Zeno
//! guard, non-finite handling and the banded linear algebra.

use bgc::runtime::lu::{BandLu, Complex, DenseLu};
use bgc::runtime::solver::{
    integrate, Integrator, Method, OdeSystem, SolverError, SolverErrorKind, SolverOptions, Stats,
};

type Rhs = Box<dyn FnMut(f64, &[f64], &[i8], &mut [f64])>;
type Sw = Box<dyn FnMut(f64, &[f64], &mut [f64])>;

/// A system built from closures.
struct FnSys {
    n: usize,
    ns: usize,
    f: Rhs,
    j: Rhs,
    g: Sw,
    te: Vec<f64>,
}

impl FnSys {
    fn new(n: usize, f: Rhs, j: Rhs) -> Self {
        FnSys {
            n,
            ns: 0,
            f,
            j,
            g: Box::new(|_, _, _| {}),
            te: Vec::new(),
        }
    }
    fn with_switches(mut self, ns: usize, g: Sw) -> Self {
        self.ns = ns;
        self.g = g;
        self
    }
    fn with_time_events(mut self, te: Vec<f64>) -> Self {
        self.te = te;
        self
    }
}

impl OdeSystem for FnSys {
    fn n_states(&self) -> usize {
        self.n
    }
    fn n_switches(&self) -> usize {
        self.ns
    }
    fn rhs(&mut self, t: f64, x: &[f64], modes: &[i8], dx: &mut [f64]) {
        (self.f)(t, x, modes, dx)
    }
    fn jacobian(&mut self, t: f64, x: &[f64], modes: &[i8], jac: &mut [f64]) {
        (self.j)(t, x, modes, jac)
    }
    fn switches(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        (self.g)(t, x, g)
    }
    fn time_events(&self) -> &[f64] {
        &self.te
    }
}

const METHODS: [Method; 3] = [Method::Dopri5, Method::Radau5, Method::Rodas4];

type Rows = Vec<(f64, Vec<f64>)>;

fn opts(n: usize, method: Method, rtol: f64, atol: f64) -> SolverOptions {
    let mut o = SolverOptions::new(n);
    o.method = method;
    o.rtol = rtol;
    o.atol = vec![atol; n];
    o
}

fn run<S: OdeSystem>(
    sys: &mut S,
    x0: &[f64],
    t_out: &[f64],
    o: &SolverOptions,
) -> (Rows, Result<Stats, SolverError>) {
    let mut rows = Vec::new();
    let res = integrate(sys, t_out[0], x0, t_out, o, &mut |t, x| {
        rows.push((t, x.to_vec()));
        true
    });
    (rows, res)
}

fn grid(t0: f64, t1: f64, m: usize) -> Vec<f64> {
    let mut g: Vec<f64> = (0..=m)
        .map(|i| t0 + (t1 - t0) * i as f64 / m as f64)
        .collect();
    g[m] = t1;
    g
}

fn decay() -> FnSys {
    FnSys::new(
        1,
        Box::new(|_, x, _, dx| dx[0] = -x[0]),
        Box::new(|_, _, _, j| j[0] = -1.0),
    )
}

fn oscillator() -> FnSys {
    FnSys::new(
        2,
        Box::new(|_, x, _, dx| {
            dx[0] = x[1];
            dx[1] = -x[0];
        }),
        Box::new(|_, _, _, j| j.copy_from_slice(&[0.0, 1.0, -1.0, 0.0])),
    )
}

fn rlc() -> FnSys {
    FnSys::new(
        2,
        Box::new(|_, x, _, dx| {
            dx[0] = x[1];
            dx[1] = 1.0 - x[0] - x[1];
        }),
        Box::new(|_, _, _, j| j.copy_from_slice(&[0.0, 1.0, -1.0, -1.0])),
    )
}

fn robertson() -> FnSys {
    FnSys::new(
        3,
        Box::new(|_, y, _, dy| {
            dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
            dy[2] = 3e7 * y[1] * y[1];
            dy[1] = -dy[0] - dy[2];
        }),
        Box::new(|_, y, _, j| {
            j.copy_from_slice(&[
                -0.04,
                1e4 * y[2],
                1e4 * y[1],
                0.04,
                -1e4 * y[2] - 6e7 * y[1],
                -1e4 * y[1],
                0.0,
                6e7 * y[1],
                0.0,
            ])
        }),
    )
}

fn van_der_pol(mu: f64) -> FnSys {
    FnSys::new(
        2,
        Box::new(move |_, y, _, dy| {
            dy[0] = y[1];
            dy[1] = mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
        }),
        Box::new(move |_, y, _, j| {
            j.copy_from_slice(&[
                0.0,
                1.0,
                -2.0 * mu * y[0] * y[1] - 1.0,
                mu * (1.0 - y[0] * y[0]),
            ])
        }),
    )
}

/// Compliance `C = V/B` fed by `Q` and drained by `k sign(P) sqrt|P|`, with the
/// sign and abs frozen at the mode `s` of `g = P`; the Jacobian is infinite at
/// `P = 0` in modes `+-1` (deliberately not capped).
fn orifice() -> FnSys {
    const C: f64 = 1e-5 / 1e9;
    const Q: f64 = 1e-4;
    const K: f64 = 1e-7;
    FnSys::new(
        1,
        Box::new(|_, x, m, dx| {
            let s = m[0] as f64;
            dx[0] = (Q - K * s * (s * x[0]).sqrt()) / C;
        }),
        Box::new(|_, x, m, j| {
            let s = m[0] as f64;
            j[0] = if m[0] == 0 {
                0.0
            } else {
                -K * 0.5 / (s * x[0]).sqrt() / C
            };
        }),
    )
    .with_switches(1, Box::new(|_, x, g| g[0] = x[0]))
}

fn max_rel_err(rows: &Rows, exact: impl Fn(f64) -> f64) -> f64 {
    rows.iter()
        .map(|(t, x)| ((x[0] - exact(*t)) / exact(*t)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn lu_dense_real_complex_and_banded_solve() {
    // A diagonally weak 5x5 system that needs pivoting.
    let n = 5;
    let a: Vec<f64> = (0..n * n)
        .map(|k| {
            let (i, j) = (k / n, k % n);
            let v = ((3 * i + 5 * j + 1) as f64).sin();
            if i == j {
                1e-3 * v
            } else {
                v
            }
        })
        .collect();
    let xs: Vec<f64> = (0..n).map(|i| i as f64 + 1.0).collect();
    let mut b: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| a[i * n + j] * xs[j]).sum())
        .collect();
    let mut lu = DenseLu::new(n);
    lu.a_mut().copy_from_slice(&a);
    lu.factor().unwrap();
    lu.solve(&mut b);
    for i in 0..n {
        assert!((b[i] - xs[i]).abs() < 1e-10, "dense LU: {b:?}");
    }
    // Complex: (A + i D) z = rhs with z = xs + i xs.
    let mut clu = DenseLu::<Complex>::new(n);
    for (k, entry) in clu.a_mut().iter_mut().enumerate() {
        let diagonal = k / n == k % n;
        *entry = Complex::new(a[k], if diagonal { 2.0 } else { 0.0 });
    }
    let mut bc = vec![Complex::default(); n];
    for i in 0..n {
        for j in 0..n {
            let (ar, ai) = (a[i * n + j], if i == j { 2.0 } else { 0.0 });
            bc[i].re += ar * xs[j] - ai * xs[j];
            bc[i].im += ar * xs[j] + ai * xs[j];
        }
    }
    clu.factor().unwrap();
    clu.solve(&mut bc);
    for i in 0..n {
        assert!((bc[i].re - xs[i]).abs() < 1e-10 && (bc[i].im - xs[i]).abs() < 1e-10);
    }
    // Banded (ml = 2, mu = 1) with tiny diagonal (forces swaps) vs dense.
    let (n, ml, mu) = (30, 2, 1);
    let mut dense = vec![0.0; n * n];
    let mut band = BandLu::new(n, ml, mu);
    band.clear();
    for i in 0..n {
        for j in i.saturating_sub(ml)..=(i + mu).min(n - 1) {
            let v = if i == j {
                1e-4
            } else {
                1.0 + ((i + 2 * j) % 3) as f64
            };
            dense[i * n + j] = v;
            band.set(i, j, v);
        }
    }
    let xs: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
    let b: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| dense[i * n + j] * xs[j]).sum())
        .collect();
    band.factor().unwrap();
    let mut bb = b.clone();
    band.solve(&mut bb);
    for i in 0..n {
        assert!(
            (bb[i] - xs[i]).abs() < 1e-9,
            "band LU at {i}: {} vs {}",
            bb[i],
            xs[i]
        );
    }
    // Singular matrix is reported.
    let mut lu = DenseLu::new(2);
    lu.a_mut().copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
    assert!(lu.factor().is_err());
}

#[test]
fn exponential_decay_every_method() {
    let t_out = grid(0.0, 10.0, 100);
    for m in METHODS {
        let (rows, res) = run(&mut decay(), &[1.0], &t_out, &opts(1, m, 1e-10, 1e-12));
        let stats = res.unwrap();
        assert_eq!(rows.len(), t_out.len());
        for (r, t) in rows.iter().zip(&t_out) {
            assert_eq!(r.0, *t, "{m:?}: output times are the grid times");
        }
        let err = max_rel_err(&rows, |t| (-t).exp());
        assert!(err < 1e-7, "{m:?}: max rel err {err:e}, {stats:?}");
    }
}

#[test]
fn harmonic_oscillator_twenty_periods() {
    let t_end = 40.0 * std::f64::consts::PI;
    let t_out = grid(0.0, t_end, 400);
    for m in METHODS {
        let (rows, res) = run(
            &mut oscillator(),
            &[1.0, 0.0],
            &t_out,
            &opts(2, m, 1e-10, 1e-12),
        );
        res.unwrap();
        let mut worst_energy: f64 = 0.0;
        let mut worst_phase: f64 = 0.0;
        for (t, x) in &rows {
            worst_energy = worst_energy.max((x[0] * x[0] + x[1] * x[1] - 1.0).abs());
            worst_phase = worst_phase
                .max((x[0] - t.cos()).abs())
                .max((x[1] + t.sin()).abs());
        }
        assert!(worst_energy < 1e-6, "{m:?}: energy error {worst_energy:e}");
        assert!(worst_phase < 1e-6, "{m:?}: phase error {worst_phase:e}");
    }
}

#[test]
fn series_rlc_step_response() {
    let w = 3f64.sqrt() / 2.0;
    let q = |t: f64| 1.0 - (-t / 2.0).exp() * ((w * t).cos() + (w * t).sin() / 3f64.sqrt());
    let p = |t: f64| 2.0 / 3f64.sqrt() * (-t / 2.0).exp() * (w * t).sin();
    let t_out = grid(0.0, 20.0, 200);
    for m in METHODS {
        let (rows, res) = run(&mut rlc(), &[0.0, 0.0], &t_out, &opts(2, m, 1e-9, 1e-11));
        res.unwrap();
        for (t, x) in &rows {
            let (eq, ep) = ((x[0] - q(*t)).abs(), (x[1] - p(*t)).abs());
            assert!(
                eq <= 1e-6 * q(*t).abs() + 1e-9,
                "{m:?} q at {t}: {} vs {}",
                x[0],
                q(*t)
            );
            assert!(
                ep <= 1e-6 * p(*t).abs() + 1e-9,
                "{m:?} p at {t}: {} vs {}",
                x[1],
                p(*t)
            );
        }
    }
}

#[test]
fn robertson_stiff() {
    let t_out = vec![0.0, 0.4, 4.0, 40.0, 400.0, 4e3, 4e4, 1e5];
    for m in [Method::Radau5, Method::Rodas4] {
        let mut o = opts(3, m, 1e-8, 1e-12);
        o.atol[1] = 1e-16;
        let (rows, res) = run(&mut robertson(), &[1.0, 0.0, 0.0], &t_out, &o);
        let stats = res.unwrap();
        let y40 = &rows[3].1;
        assert_eq!(rows[3].0, 40.0);
        let reference = [0.7158270687, 9.185534764e-6, 0.2841637457];
        for i in 0..3 {
            let rel = ((y40[i] - reference[i]) / reference[i]).abs();
            assert!(
                rel < 1e-6,
                "{m:?} y{} at 40: {} vs {} ({rel:e})",
                i + 1,
                y40[i],
                reference[i]
            );
        }
        for (_, y) in &rows {
            assert!((y[0] + y[1] + y[2] - 1.0).abs() < 1e-8, "mass conservation");
        }
        assert!(stats.steps < 2000, "{m:?}: {stats:?}");
        println!("Robertson to 1e5, {m:?}, rtol 1e-8: {stats:?}");
    }
}

#[test]
fn van_der_pol_stiff_vs_explicit() {
    let t_out = grid(0.0, 3000.0, 30);
    let mut finals = Vec::new();
    for m in [Method::Radau5, Method::Rodas4] {
        let (rows, res) = run(
            &mut van_der_pol(1000.0),
            &[2.0, 0.0],
            &t_out,
            &opts(2, m, 1e-7, 1e-9),
        );
        let stats = res.unwrap();
        assert!(stats.steps < 5000, "{m:?}: {stats:?}");
        assert!(rows.iter().all(|(_, y)| y[0].abs() < 2.1));
        finals.push(rows.last().unwrap().1[0]);
        println!("Van der Pol mu=1000 on [0,3000], {m:?}, rtol 1e-7: {stats:?}");
    }
    assert!(
        (finals[0] - finals[1]).abs() < 1e-3 * finals[0].abs(),
        "{finals:?}"
    );
    let mut o = opts(2, Method::Dopri5, 1e-7, 1e-9);
    o.max_steps = 100_000;
    let (_, res) = run(&mut van_der_pol(1000.0), &[2.0, 0.0], &t_out, &o);
    let e = res.unwrap_err();
    assert_eq!(e.kind, SolverErrorKind::TooManySteps);
    assert!(e.t < 3000.0 && e.x.iter().all(|v| v.is_finite()));
    println!(
        "Van der Pol DOPRI5: stopped at t = {} after {:?}",
        e.t, e.stats
    );
}

#[test]
fn auto_picks_explicit_for_nonstiff_and_implicit_for_stiff() {
    let o = opts(1, Method::Auto, 1e-6, 1e-9);
    let i = Integrator::new(&mut decay(), 0.0, &[1.0], 10.0, &o).unwrap();
    assert_eq!(i.method(), Method::Dopri5);
    let o = opts(3, Method::Auto, 1e-6, 1e-9);
    let i = Integrator::new(&mut robertson(), 0.0, &[1.0, 0.0, 0.0], 1e5, &o).unwrap();
    assert_eq!(i.method(), Method::Radau5);
}

/// `auto` follows stiffness, not size: on a chain of 1000 masses (2000
/// states, banded) that oscillates with frequencies up to 200 rad/s but
/// decays slowly, it runs DOPRI5 to the end (Hairer's test does not take
/// the oscillation for stiffness), in fewer right-hand sides than Rodas4
/// takes, to the same result; with strong damping (decay rates up to
/// 1e4 / s) it starts on Rodas4 on the band.
#[test]
fn auto_follows_stiffness_not_size() {
    let masses = 1000;
    let n = 2 * masses;
    let chain = |damp| Chain {
        masses,
        band: Some((3, 1)),
        exact_band: true,
        damp,
    };
    let x0 = vec![0.0; n];
    let t_out = grid(0.0, 2.0, 20);
    let (auto_rows, auto_stats) = {
        let o = opts(n, Method::Auto, 1e-6, 1e-9);
        let mut sys = chain(DAMP);
        let mut integ = Integrator::new(&mut sys, 0.0, &x0, 2.0, &o).unwrap();
        assert_eq!(integ.method(), Method::Dopri5);
        integ.advance_to(&mut sys, 2.0).unwrap();
        assert_eq!(integ.method(), Method::Dopri5, "no stiffness switch");
        assert_eq!(integ.recovery_stats().stiffness_switches, 0);
        let (rows, stats) = run(&mut chain(DAMP), &x0, &t_out, &o);
        (rows, stats.unwrap())
    };
    let (rodas_rows, rodas_stats) = run(
        &mut chain(DAMP),
        &x0,
        &t_out,
        &opts(n, Method::Rodas4, 1e-6, 1e-9),
    );
    let rodas_stats = rodas_stats.unwrap();
    let (reference, _) = run(
        &mut chain(DAMP),
        &x0,
        &t_out,
        &opts(n, Method::Rodas4, 1e-10, 1e-14),
    );
    let scale = reference
        .iter()
        .flat_map(|r| r.1.iter())
        .fold(0.0f64, |a, v| a.max(v.abs()));
    let error = |rows: &[(f64, Vec<f64>)]| {
        rows.iter()
            .zip(&reference)
            .flat_map(|(a, b)| a.1.iter().zip(&b.1).map(|(x, y)| (x - y).abs()))
            .fold(0.0f64, f64::max)
            / scale
    };
    let (e_auto, e_rodas) = (error(&auto_rows), error(&rodas_rows));
    println!("chain of 1000: auto (DOPRI5) {auto_stats:?}, error {e_auto:e}; Rodas4 {rodas_stats:?}, error {e_rodas:e}");
    assert!(
        e_auto <= 1e-2 && e_auto <= 10.0 * e_rodas,
        "{e_auto:e} vs {e_rodas:e}"
    );
    assert!(
        auto_stats.rhs_evals < rodas_stats.rhs_evals,
        "{auto_stats:?} vs {rodas_stats:?}"
    );
    let o = opts(n, Method::Auto, 1e-6, 1e-9);
    let integ = Integrator::new(&mut chain(1e4), 0.0, &x0, 2.0, &o).unwrap();
    assert_eq!(integ.method(), Method::Rodas4);
    assert_eq!(integ.linear_algebra(), "banded");
}

/// x' = 1 below x = 0.5 and 2 above, switching function x - 0.5.
fn slope_change() -> FnSys {
    FnSys::new(
        1,
        Box::new(|_, _, m, dx| dx[0] = if m[0] > 0 { 2.0 } else { 1.0 }),
        Box::new(|_, _, _, j| j[0] = 0.0),
    )
    .with_switches(1, Box::new(|_, x, g| g[0] = x[0] - 0.5))
}

#[test]
fn state_event_located_exactly() {
    let t_out = grid(0.0, 1.0, 100);
    let exact = |t: f64| if t <= 0.5 { t } else { 0.5 + 2.0 * (t - 0.5) };
    for m in METHODS {
        let (rows, res) = run(
            &mut slope_change(),
            &[0.0],
            &t_out,
            &opts(1, m, 1e-8, 1e-10),
        );
        let stats = res.unwrap();
        // One crossing; a second event only if the crossing lands on g == 0
        // exactly (mode 0 for one discarded step, the sign(0) = 0 rule).
        assert!(stats.events == 1 || stats.events == 2, "{m:?}: {stats:?}");
        assert_eq!(rows.len(), t_out.len());
        for (t, x) in &rows {
            assert!(
                (x[0] - exact(*t)).abs() < 1e-12,
                "{m:?} at {t}: {} vs {}",
                x[0],
                exact(*t)
            );
        }
    }
    // The crossing time itself, from a real-time style loop.
    let o = opts(1, Method::Dopri5, 1e-8, 1e-10);
    let mut sys = slope_change();
    let mut integ = Integrator::new(&mut sys, 0.0, &[0.0], 1.0, &o).unwrap();
    integ.advance_to(&mut sys, 0.7).unwrap();
    assert_eq!(integ.t(), 0.7);
    assert_eq!(integ.modes(), &[1]);
    // x(0.7) = 0.5 + 2 (0.7 - t*) gives t* back.
    let t_star = 0.7 - (integ.x()[0] - 0.5) / 2.0;
    assert!((t_star - 0.5).abs() < 1e-10, "t* = {t_star}");
}

#[test]
fn time_event_jump_hit_exactly() {
    // x' = 1 before t = 0.3 and -1 from it on (a jump in t alone).
    let mk = || {
        FnSys::new(
            1,
            Box::new(|t, _, _, dx| dx[0] = if t >= 0.3 { -1.0 } else { 1.0 }),
            Box::new(|_, _, _, j| j[0] = 0.0),
        )
        .with_time_events(vec![0.3])
    };
    let t_out = grid(0.0, 1.0, 100);
    let exact = |t: f64| if t <= 0.3 { t } else { 0.6 - t };
    for m in METHODS {
        let (rows, res) = run(&mut mk(), &[0.0], &t_out, &opts(1, m, 1e-8, 1e-10));
        res.unwrap();
        for (t, x) in &rows {
            assert!(
                (x[0] - exact(*t)).abs() < 1e-12,
                "{m:?} at {t}: {} vs {}",
                x[0],
                exact(*t)
            );
        }
    }
    // A ramp corner: x' = min(t, 0.3).
    let mut ramp = FnSys::new(
        1,
        Box::new(|t, _, _, dx| dx[0] = t.min(0.3)),
        Box::new(|_, _, _, j| j[0] = 0.0),
    )
    .with_time_events(vec![0.3]);
    let exact = |t: f64| {
        if t <= 0.3 {
            t * t / 2.0
        } else {
            0.045 + 0.3 * (t - 0.3)
        }
    };
    let (rows, res) = run(
        &mut ramp,
        &[0.0],
        &t_out,
        &opts(1, Method::Dopri5, 1e-10, 1e-12),
    );
    res.unwrap();
    for (t, x) in &rows {
        assert!(
            (x[0] - exact(*t)).abs() < 1e-12,
            "ramp at {t}: {} vs {}",
            x[0],
            exact(*t)
        );
    }
}

#[test]
fn sign_zero_at_start_is_mode_zero_then_event_at_start() {
    // x' = 1 + mode; g = x = 0 at start: mode 0, then x > 0 gives mode +1 from t = 0.
    let mk = || {
        FnSys::new(
            1,
            Box::new(|_, _, m, dx| dx[0] = 1.0 + m[0] as f64),
            Box::new(|_, _, _, j| j[0] = 0.0),
        )
        .with_switches(1, Box::new(|_, x, g| g[0] = x[0]))
    };
    for m in METHODS {
        let o = opts(1, m, 1e-8, 1e-10);
        let mut sys = mk();
        let mut integ = Integrator::new(&mut sys, 0.0, &[0.0], 1.0, &o).unwrap();
        assert_eq!(integ.modes(), &[0]);
        integ.advance_to(&mut sys, 1.0).unwrap();
        assert_eq!(integ.modes(), &[1]);
        assert!(
            (integ.x()[0] - 2.0).abs() < 1e-12,
            "{m:?}: {}",
            integ.x()[0]
        );
        assert_eq!(integ.stats().events, 1);
    }
}

#[test]
fn sign_sliding_and_zeno_chattering_do_not_stall() {
    let mk = |bias: f64| {
        FnSys::new(
            1,
            Box::new(move |_, _, m, dx| dx[0] = bias - m[0] as f64),
            Box::new(|_, _, _, j| j[0] = 0.0),
        )
        .with_switches(1, Box::new(|_, x, g| g[0] = x[0]))
    };
    for m in METHODS {
        // x' = -sign(x): reaches 0 at t = 1 and stays (mode 0 there: exact).
        let t_out = grid(0.0, 2.0, 20);
        let (rows, res) = run(&mut mk(0.0), &[1.0], &t_out, &opts(1, m, 1e-8, 1e-10));
        let stats = res.unwrap();
        assert!((rows[5].1[0] - 0.5).abs() < 1e-12);
        for (t, x) in &rows {
            let exact = (1.0 - t).max(0.0);
            assert!((x[0] - exact).abs() < 1e-8, "{m:?} at {t}: {}", x[0]);
        }
        println!("x' = -sign(x), {m:?}: {stats:?}");
        // x' = 0.5 - sign(x): a sliding mode at x = 0 from t = 2 on, where the
        // frozen modes chatter; the Zeno guard must engage and keep |x| small.
        let t_out = grid(0.0, 4.0, 40);
        let (rows, res) = run(&mut mk(0.5), &[1.0], &t_out, &opts(1, m, 1e-8, 1e-10));
        let stats = res.unwrap();
        assert!(stats.zeno_holds >= 1, "{m:?}: {stats:?}");
        for (t, x) in &rows {
            let exact = (1.0 - 0.5 * t).max(0.0);
            // While on hold (mode 0) x drifts at |x'| = 0.5 for at most
            // 1e-3 * span = 4e-3: the documented cost of the fallback.
            assert!((x[0] - exact).abs() < 3e-3, "{m:?} at {t}: {}", x[0]);
        }
        assert!((rows[10].1[0] - 0.5).abs() < 1e-12);
        println!("x' = 0.5 - sign(x), {m:?}: {stats:?}");
    }
}

#[test]
fn orifice_compliance_through_infinite_slope() {
    // Steady state: Q = k sqrt(P) -> P = (Q/k)^2 = 1e6 Pa.
    let t_out = grid(0.0, 0.1, 100);
    for m in [Method::Radau5, Method::Rodas4, Method::Dopri5, Method::Auto] {
        let (rows, res) = run(&mut orifice(), &[0.0], &t_out, &opts(1, m, 1e-6, 1e-3));
        let stats = res.unwrap_or_else(|e| panic!("{m:?}: {e} {:?}", e.stats));
        let p_end = rows.last().unwrap().1[0];
        assert!(
            ((p_end - 1e6) / 1e6).abs() < 1e-6,
            "{m:?}: P(0.1) = {p_end}"
        );
        assert!(rows.iter().all(|(_, x)| x[0] >= 0.0 && x[0] < 1.0 + 1e6));
        println!("orifice toy, {m:?}: {stats:?}");
    }
}

#[test]
fn nan_after_t1_is_reported() {
    for m in METHODS {
        let mut sys = FnSys::new(
            2,
            Box::new(|t, x, _, dx| {
                dx[0] = -x[0];
                dx[1] = if t > 1.0 { f64::NAN } else { -2.0 * x[1] };
            }),
            Box::new(|_, _, _, j| j.copy_from_slice(&[-1.0, 0.0, 0.0, -2.0])),
        );
        let t_out = grid(0.0, 2.0, 20);
        let (rows, res) = run(&mut sys, &[1.0, 1.0], &t_out, &opts(2, m, 1e-8, 1e-10));
        let e = res.unwrap_err();
        assert_eq!(
            e.kind,
            SolverErrorKind::NonFinite { state: 1 },
            "{m:?}: {e}"
        );
        assert!((e.t - 1.0).abs() < 1e-6, "{m:?}: t = {}", e.t);
        assert!(rows.len() >= 10, "{m:?}: rows up to t = 0.9 delivered");
        for (t, x) in &rows {
            assert!(*t <= 1.0 && (x[0] - (-t).exp()).abs() < 1e-6);
        }
    }
}

#[test]
fn real_time_loop_advance_to() {
    let o = opts(1, Method::Rodas4, 1e-9, 1e-12);
    let mut sys = decay();
    let mut integ = Integrator::new(&mut sys, 0.0, &[1.0], 1.0, &o).unwrap();
    for k in 1..=100 {
        let tk = k as f64 * 0.01;
        integ.advance_to(&mut sys, tk).unwrap();
        assert_eq!(integ.t(), tk);
    }
    assert!((integ.x()[0] - (-1f64).exp()).abs() < 1e-8);
    assert!(integ.advance_to(&mut sys, 0.5).is_err(), "no going back");
}

#[test]
fn invalid_input_rejected() {
    let mut o = opts(1, Method::Dopri5, 1e-6, 1e-9);
    let (_, res) = run(&mut decay(), &[1.0], &[1.0, 0.5], &o);
    assert!(matches!(
        res.unwrap_err().kind,
        SolverErrorKind::InvalidInput(_)
    ));
    o.atol = vec![];
    let (_, res) = run(&mut decay(), &[1.0], &[0.0, 1.0], &o);
    assert!(matches!(
        res.unwrap_err().kind,
        SolverErrorKind::InvalidInput(_)
    ));
}

/// A damped chain of masses with fixed ends, states `[q1, p1, q2, p2, ..]`,
/// forced at the first mass; bandwidth (3, 1).
struct Chain {
    masses: usize,
    band: Option<(usize, usize)>,
    exact_band: bool,
    /// The damping of each mass (per unit velocity).
    damp: f64,
}

const KS: f64 = 1e4;
/// Light damping: the chain oscillates (eigenvalues about `-0.5 +- i w`,
/// `w` up to `2 sqrt(KS)`), it is not stiff.
const DAMP: f64 = 1.0;

impl OdeSystem for Chain {
    fn n_states(&self) -> usize {
        2 * self.masses
    }
    fn n_switches(&self) -> usize {
        0
    }
    fn rhs(&mut self, t: f64, x: &[f64], _: &[i8], dx: &mut [f64]) {
        let m = self.masses;
        for i in 0..m {
            let q = x[2 * i];
            let ql = if i > 0 { x[2 * i - 2] } else { 0.0 };
            let qr = if i + 1 < m { x[2 * i + 2] } else { 0.0 };
            dx[2 * i] = x[2 * i + 1];
            dx[2 * i + 1] = KS * (ql - 2.0 * q + qr) - self.damp * x[2 * i + 1];
        }
        dx[1] += (3.0 * t).sin();
    }
    fn jacobian(&mut self, _: f64, _: &[f64], _: &[i8], jac: &mut [f64]) {
        let n = 2 * self.masses;
        jac.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..self.masses {
            jac[(2 * i) * n + 2 * i + 1] = 1.0;
            let r = (2 * i + 1) * n;
            jac[r + 2 * i] = -2.0 * KS;
            jac[r + 2 * i + 1] = -self.damp;
            if i > 0 {
                jac[r + 2 * i - 2] = KS;
            }
            if i + 1 < self.masses {
                jac[r + 2 * i + 2] = KS;
            }
        }
    }
    fn switches(&mut self, _: f64, _: &[f64], _: &mut [f64]) {}
    fn time_events(&self) -> &[f64] {
        &[]
    }
    fn bandwidth(&self) -> Option<(usize, usize)> {
        self.band
    }
    fn jacobian_band(&mut self, _: f64, _: &[f64], _: &[i8], band: &mut [f64]) -> bool {
        if !self.exact_band {
            return false;
        }
        let (ml, w) = (3, 5);
        band.iter_mut().for_each(|v| *v = 0.0);
        let mut set = |i: usize, j: usize, v: f64| band[i * w + (j + ml - i)] = v;
        for i in 0..self.masses {
            set(2 * i, 2 * i + 1, 1.0);
            set(2 * i + 1, 2 * i, -2.0 * KS);
            set(2 * i + 1, 2 * i + 1, -self.damp);
            if i > 0 {
                set(2 * i + 1, 2 * i - 2, KS);
            }
            if i + 1 < self.masses {
                set(2 * i + 1, 2 * i + 2, KS);
            }
        }
        true
    }
}

#[test]
fn banded_chain_matches_dense() {
    let masses = 100;
    let n = 2 * masses;
    let t_out = grid(0.0, 2.0, 20);
    let o = opts(n, Method::Rodas4, 1e-6, 1e-9);
    let x0 = vec![0.0; n];
    let mut dense = Chain {
        masses,
        band: None,
        exact_band: false,
        damp: DAMP,
    };
    let (rd, sd) = run(&mut dense, &x0, &t_out, &o);
    let mut banded = Chain {
        masses,
        band: Some((3, 1)),
        exact_band: true,
        damp: DAMP,
    };
    let (rb, sb) = run(&mut banded, &x0, &t_out, &o);
    let mut fd = Chain {
        masses,
        band: Some((3, 1)),
        exact_band: false,
        damp: DAMP,
    };
    let (rf, sf) = run(&mut fd, &x0, &t_out, &o);
    let (sd, sb, sf) = (sd.unwrap(), sb.unwrap(), sf.unwrap());
    let scale = rd
        .iter()
        .flat_map(|r| r.1.iter())
        .fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(scale > 1e-6, "the chain moves");
    let mut diff_b: f64 = 0.0;
    let mut diff_f: f64 = 0.0;
    for ((a, b), c) in rd.iter().zip(&rb).zip(&rf) {
        for i in 0..n {
            diff_b = diff_b.max((a.1[i] - b.1[i]).abs());
            diff_f = diff_f.max((a.1[i] - c.1[i]).abs());
        }
    }
    assert!(
        diff_b <= 1e-10 * scale,
        "banded vs dense: {diff_b:e} (scale {scale:e})"
    );
    assert!(
        diff_f <= 1e-4 * scale,
        "FD band vs dense: {diff_f:e} (scale {scale:e})"
    );
    assert_eq!(sd.steps, sb.steps);
    println!("chain of {masses}: dense {sd:?}\n  banded {sb:?}\n  FD banded {sf:?}");

    // 1000 masses (2000 states), banded only: Rodas4 on the band.
    let masses = 1000;
    let n = 2 * masses;
    let mut big = Chain {
        masses,
        band: Some((3, 1)),
        exact_band: true,
        damp: DAMP,
    };
    let o = opts(n, Method::Rodas4, 1e-6, 1e-9);
    let start = std::time::Instant::now();
    let mut integ = Integrator::new(&mut big, 0.0, &vec![0.0; n], 2.0, &o).unwrap();
    assert_eq!(integ.linear_algebra(), "banded");
    integ.advance_to(&mut big, 2.0).unwrap();
    // Far from the forced end the chain has not moved yet; near it, it has.
    assert!(integ.x()[0].abs() > 1e-6 && integ.x()[n - 2].abs() < 1e-12);
    println!(
        "chain of 1000 banded Rodas4 to t=2: {:?} in {:?}",
        integ.stats(),
        start.elapsed()
    );
}

#[test]
fn a_row_in_a_sliding_mode_reads_the_other_functions_at_their_true_signs() {
    // x0' = -sign(x0) + 0.5: slides on x0 = 0 from t = 2/3 (a Zeno hold, the
    // row a blend). x1 = (t - 1)^2 - 2.5e-9 dips below 0 for 1e-4 s around
    // t = 1, inside one step: the step's frozen mode of g1 = x1 stays +1 (an
    // even number of crossings in a step is not seen), but the row at t = 1
    // lies across its surface and must read the side it is on, -1, as a row
    // with no blend does (its law there may exist only on that side:
    // `sqrt(abs(e))` read as `sqrt(e)`).
    let dip = 2.5e-9;
    let mk = || {
        FnSys::new(
            2,
            Box::new(|t, _, m, dx| {
                dx[0] = 0.5 - m[0] as f64;
                dx[1] = 2.0 * (t - 1.0);
            }),
            Box::new(|_, _, _, j| j.fill(0.0)),
        )
        .with_switches(
            2,
            Box::new(|_, x, g| {
                g[0] = x[0];
                g[1] = x[1];
            }),
        )
    };
    for m in METHODS {
        let o = opts(2, m, 1e-8, 1e-10);
        let mut sys = mk();
        let x0 = [1.0 / 3.0, 1.0 - dip];
        let mut integ = Integrator::new(&mut sys, 0.0, &x0, 2.0, &o).unwrap();
        let mut seen = None;
        integ
            .advance_with_output(&mut sys, 2.0, &[0.5, 1.0, 1.5], &mut |t, x, blend| {
                if t == 1.0 {
                    seen = Some((x[1], blend.count, blend.modes[1]));
                }
                true
            })
            .unwrap();
        let (x1, count, mode) = seen.expect("the row at t = 1");
        assert!(x1 < 0.0, "{m:?}: x1 = {x1} at t = 1");
        assert!(count >= 1, "{m:?}: x0 is not on hold at t = 1");
        assert_eq!(mode, -1, "{m:?}: the row read g1 in its step's mode");
    }
}
