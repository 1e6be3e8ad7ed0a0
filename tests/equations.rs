//! Tests of the equations stage (`bgc::equations`): derived right-hand sides
//! against hand-derived equations (RLC, the relief valve of
//! shared/relief-valve/PARAMETERS.md section 2, algebraic loops, derivative
//! causality), the symbolic Jacobian against the analytic matrix and finite
//! differences, the power balance at every junction, and the size and band
//! of a long chain.

use bgc::diagnostics::Sink;
use bgc::equations::{derive, Equations, Model};
use bgc::graph::{BondGraph, NodeKind};
use bgc::runtime::solver::OdeSystem;
use std::time::Instant;

/// A small deterministic generator (xorshift64*), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (v >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

struct Loaded {
    graph: BondGraph,
    eq: Equations,
    model: Model,
    params: Vec<f64>,
}

fn load(source: &str) -> Loaded {
    let checked = bgc::check(source);
    assert!(!checked.has_errors(), "{:#?}", checked.diagnostics);
    let graph = checked.graph.expect("a graph");
    let causality = checked.causality.expect("a causality");
    let dimensions = checked.dimensions.expect("dimensions");
    let mut sink = Sink::new();
    let eq = derive(&graph, &causality, &dimensions, &mut sink);
    assert!(!sink.has_errors(), "{:#?}", sink.diagnostics());
    let params = graph.param_values(&[]).expect("parameters evaluate");
    let model = eq.compile(&params).expect("compiles");
    Loaded {
        graph,
        eq,
        model,
        params,
    }
}

fn model_file(name: &str) -> String {
    std::fs::read_to_string(format!("{}/models/{name}", env!("CARGO_MANIFEST_DIR")))
        .expect("model file")
}

impl Loaded {
    fn param(&self, name: &str) -> f64 {
        self.params[self
            .graph
            .param_by_name(name)
            .unwrap_or_else(|| panic!("param {name}"))
            .0]
    }
    fn state(&self, name: &str) -> usize {
        self.eq
            .state_by_name(name)
            .unwrap_or_else(|| panic!("no state {name}: {:?}", self.eq.states))
    }
    fn rhs_true_modes(&mut self, t: f64, x: &[f64]) -> Vec<f64> {
        let modes = self.model.true_modes(t, x);
        let mut dx = vec![0.0; x.len()];
        self.model.rhs(t, x, &modes, &mut dx);
        dx
    }
    fn dense_jacobian(&mut self, t: f64, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        let modes = self.model.true_modes(t, x);
        let mut jac = vec![0.0; n * n];
        self.model.jacobian(t, x, &modes, &mut jac);
        jac
    }
    /// Central differences in the modes of `(t, x)`, steps `h[j]`.
    fn fd_jacobian(&mut self, t: f64, x: &[f64], h: &[f64]) -> Vec<f64> {
        let n = x.len();
        let modes = self.model.true_modes(t, x);
        let mut jac = vec![0.0; n * n];
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            let mut xp = x.to_vec();
            let mut xm = x.to_vec();
            xp[j] += h[j];
            xm[j] -= h[j];
            self.model.rhs(t, &xp, &modes, &mut fp);
            self.model.rhs(t, &xm, &modes, &mut fm);
            for i in 0..n {
                jac[i * n + j] = (fp[i] - fm[i]) / (xp[j] - xm[j]);
            }
        }
        jac
    }
    /// The signed power sum at every junction and its scale (sum of |e f|).
    fn junction_power(&mut self, t: f64, x: &[f64]) -> Vec<(String, f64, f64)> {
        let mut values = vec![0.0; 2 * self.eq.bonds.len()];
        self.model.bond_values(t, x, &mut values);
        let g = &self.graph;
        let mut out = Vec::new();
        for node in g.nodes() {
            if !matches!(g[node].kind, NodeKind::Junction(_)) {
                continue;
            }
            let (mut sum, mut scale) = (0.0, 0.0);
            for bond in g.bonds_at(node) {
                let p = values[2 * bond.index()] * values[2 * bond.index() + 1];
                sum += if g.is_inward(node, bond) { p } else { -p };
                scale += p.abs();
            }
            out.push((g[node].name.to_string(), sum, scale));
        }
        out
    }
}

fn assert_close(what: &str, got: f64, want: f64, tol: f64, scale: f64) {
    let err = (got - want).abs();
    assert!(
        err <= tol * scale.max(want.abs()),
        "{what}: got {got:e}, want {want:e}, error {err:e} (scale {scale:e})"
    );
}

// ------------------------------------------------------------------- RLC

#[test]
fn rlc_rhs_and_jacobian() {
    let mut m = load(&model_file("rlc_series.bg"));
    let (v, r, l, c) = (m.param("V"), m.param("R"), m.param("L"), m.param("C"));
    assert_eq!((v, r, l, c), (1.0, 1.0, 1.0, 1.0));
    let (iq, ip) = (m.state("capacitor.q"), m.state("inductor.p"));
    assert_eq!(m.eq.n_states(), 2);
    let mut rng = Rng(7);
    for _ in 0..100 {
        let mut x = vec![0.0; 2];
        x[iq] = rng.range(-10.0, 10.0);
        x[ip] = rng.range(-10.0, 10.0);
        let t = rng.range(0.0, 20.0);
        let dx = m.rhs_true_modes(t, &x);
        assert_close("q'", dx[iq], x[ip] / l, 1e-14, 1.0);
        assert_close("p'", dx[ip], v - r * x[ip] / l - x[iq] / c, 1e-14, 1.0);
        let jac = m.dense_jacobian(t, &x);
        let mut exact = vec![0.0; 4];
        exact[iq * 2 + ip] = 1.0 / l;
        exact[ip * 2 + iq] = -1.0 / c;
        exact[ip * 2 + ip] = -r / l;
        assert_eq!(jac, exact, "the analytic Jacobian, exactly");
        let fd = m.fd_jacobian(t, &x, &[1e-4, 1e-4]);
        for k in 0..4 {
            assert_close("fd", jac[k], fd[k], 1e-6, 1.0);
        }
    }
    assert_eq!(m.model.x0, vec![0.0, 0.0]);
    assert!(m.eq.loops.is_empty());
}

// ----------------------------------------------------------- relief valve

/// PARAMETERS.md section 2, transcribed by hand with S replaced by S_reg (D7).
/// Returns `[dP, dP1, dP2, dx, dv, dy, dw]` and a scale for each (the sum of
/// the magnitudes of its terms).
fn relief_reference(m: &Loaded, t: f64, s: [f64; 7]) -> ([f64; 7], [f64; 7]) {
    let p = |n: &str| m.param(n);
    let pi = std::f64::consts::PI;
    let [pp, p1, p2, x, v, y, w] = s;
    let (rho, b, qp, cdv, av_max, t0, tc) = (
        p("rho"),
        p("B"),
        p("Qp"),
        p("Cdv"),
        p("av_max"),
        p("t0"),
        p("Tc"),
    );
    let (ds, mx, kx, xoo, xo, xmax, cds) = (
        p("ds"),
        p("mx"),
        p("kx"),
        p("xoo"),
        p("xo"),
        p("xmax"),
        p("Cds"),
    );
    let (cc1, phi, ls, a1, fc, v_eps, kr, fr) = (
        p("Cc1"),
        p("phi"),
        p("Ls"),
        p("a1"),
        p("fc"),
        p("v_eps"),
        p("kr"),
        p("fr"),
    );
    let (d1, l1, d2, l2, re, re_l) = (p("d1"), p("L1"), p("d2"), p("L2"), p("Re"), p("Re_l"));
    let (vol, v1, v2, dp, beta, my, ky, yo) = (
        p("V"),
        p("V1"),
        p("V2"),
        p("dp"),
        p("beta"),
        p("my"),
        p("ky"),
        p("yo"),
    );
    let (cdp, cc2, a2, kry, fry, dp_tr) =
        (p("Cdp"), p("Cc2"), p("a2"), p("kry"), p("fry"), p("dp_tr"));
    let as_ = pi * ds * ds / 4.0;
    let area1 = pi * d1 * d1 / 4.0;
    let area2 = pi * d2 * d2 / 4.0;
    let cd1 = 1.0 / (2.28 + 64.0 * l1 / (d1 * re)).sqrt();
    let cd2 = 1.0 / (2.28 + 64.0 * l2 / (d2 * re)).sqrt();
    let cdl = 1.0 / (2.28 + 64.0 * ls / (re_l * (4.0 * a1 / pi).sqrt())).sqrt();
    let kfx = rho * as_.powi(3) / (2.0 * cdl * cdl * a1 * a1);
    let gjx = 2.0 * cds * cds * phi.cos() / cc1;
    let gjy = 2.0 * cdp * cdp * beta.cos() / cc2;
    let s_reg = |d: f64| (2.0 / rho).sqrt() * d / (d * d + dp_tr * dp_tr).powf(0.25);
    let as_x = if x > xo { pi * ds * (x - xo) } else { 0.0 };
    let yc = y.max(0.0);
    let app = pi * dp * beta.sin() * yc - pi * beta.sin().powi(2) * beta.cos() * yc * yc;
    let ap = pi / 4.0 * (dp - yc * (2.0 * beta).sin()).powi(2);
    let av = if t <= t0 {
        av_max
    } else if t < t0 + tc {
        av_max * (1.0 - (t - t0) / tc)
    } else {
        0.0
    };
    let q1 = cd1 * area1 * s_reg(pp - p1);
    let qv = cdv * av * s_reg(pp);
    let qts = cds * as_x * s_reg(pp);
    let q2 = cd2 * area2 * s_reg(p1 - p2);
    let qtp = cdp * app * s_reg(p2);
    let k0 = b / (vol + as_ * x);
    let k1 = b / (v1 - as_ * x);
    let k2 = b / (v2 + ap * yc);
    let d_p = k0 * (qp - q1 - qv - qts - as_ * v);
    let d_p1 = k1 * (q1 + as_ * v - q2);
    let d_p2 = k2 * (q2 - qtp - ap * w);
    let fx = kfx * v * v.abs();
    let fjx = gjx * as_x * pp.abs();
    let fcf = fc * (pp - p1).abs() * (v / v_eps).tanh();
    let frx = if x < 0.0 {
        kr * x + fr * v
    } else if x > xmax {
        kr * (x - xmax) + fr * v
    } else {
        0.0
    };
    let forces_x = [(pp - p1) * as_, fx, kx * (x + xoo), fcf, fjx, frx];
    let d_v = (forces_x[0] - fx - kx * (x + xoo) - fcf - fjx - frx) / mx;
    let fy = rho * ap.powi(3) / (2.0 * cdp * cdp * a2 * a2) * w * w.abs();
    let fjy = gjy * app * p2.abs();
    let fry = if y < 0.0 { kry * y + fry * w } else { 0.0 };
    let forces_y = [p2 * ap, fy, ky * (y + yo), fjy, fry];
    let d_w = (p2 * ap - fy - ky * (y + yo) - fjy - fry) / my;
    let sum = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
    (
        [d_p, d_p1, d_p2, v, d_v, w, d_w],
        [
            k0 * sum(&[qp, q1, qv, qts, as_ * v]),
            k1 * sum(&[q1, as_ * v, q2]),
            k2 * sum(&[q2, qtp, ap * w]),
            v.abs(),
            sum(&forces_x) / mx,
            w.abs(),
            sum(&forces_y) / my,
        ],
    )
}

const RELIEF_STATES: [&str; 7] = ["C3.e", "C23.e", "C29.e", "C14.q", "Ix.f", "C35.q", "Iy.f"];

fn relief_point(rng: &mut Rng) -> (f64, [f64; 7]) {
    let t = rng.range(0.0, 0.2);
    let s = [
        rng.range(-1e5, 2e7),
        rng.range(-1e5, 2e7),
        rng.range(-1e5, 2e7),
        rng.range(-1e-3, 6e-3),
        rng.range(-1.0, 1.0),
        rng.range(-1e-3, 3e-3),
        rng.range(-1.0, 1.0),
    ];
    (t, s)
}

#[test]
fn relief_valve_rhs_matches_parameters_md() {
    let mut m = load(&model_file("relief_valve.bg"));
    assert_eq!(m.eq.n_states(), 7);
    let index: Vec<usize> = RELIEF_STATES.iter().map(|n| m.state(n)).collect();
    assert_eq!(m.model.time_events, vec![0.1, 0.1 + 0.015]);
    let mut rng = Rng(42);
    for _ in 0..200 {
        let (t, s) = relief_point(&mut rng);
        let mut x = vec![0.0; 7];
        for (k, &i) in index.iter().enumerate() {
            x[i] = s[k];
        }
        let dx = m.rhs_true_modes(t, &x);
        let (want, scale) = relief_reference(&m, t, s);
        for k in 0..7 {
            assert_close(
                &format!("d{}/dt at t = {t}, s = {s:?}", RELIEF_STATES[k]),
                dx[index[k]],
                want[k],
                1e-10,
                scale[k],
            );
        }
    }
    // The initial state of PARAMETERS.md section 4.
    let p0 = m.param("P0");
    let x0 = m.model.x0.clone();
    assert_eq!(x0[index[0]], p0);
    assert_eq!(
        x0[index[3]],
        -m.param("kx") * m.param("xoo") / m.param("kr")
    );
}

#[test]
fn relief_valve_jacobian_matches_finite_differences() {
    let mut m = load(&model_file("relief_valve.bg"));
    let index: Vec<usize> = RELIEF_STATES.iter().map(|n| m.state(n)).collect();
    let typical = [1e6, 1e6, 1e6, 1e-3, 0.1, 1e-3, 0.1];
    let mut typ = [0.0; 7];
    for k in 0..7 {
        typ[index[k]] = typical[k];
    }
    let mut rng = Rng(3);
    let mut tested = 0;
    while tested < 100 {
        let (t, s) = relief_point(&mut rng);
        let mut x = vec![0.0; 7];
        for (k, &i) in index.iter().enumerate() {
            x[i] = s[k];
        }
        let h: Vec<f64> = (0..7).map(|j| 1e-6 * typ[j]).collect();
        // Away from kinks: the true modes are the same over the stencil.
        let modes = m.model.true_modes(t, &x);
        let stable = (0..7).all(|j| {
            [-1.0, 1.0].iter().all(|&d| {
                let mut y = x.clone();
                y[j] += d * h[j];
                m.model.true_modes(t, &y) == modes
            })
        });
        if !stable {
            continue;
        }
        tested += 1;
        let jac = m.dense_jacobian(t, &x);
        let fd = m.fd_jacobian(t, &x, &h);
        for i in 0..7 {
            let row_scale = (0..7)
                .map(|j| jac[i * 7 + j].abs() * typ[j])
                .fold(0.0, f64::max);
            for j in 0..7 {
                let err = (jac[i * 7 + j] - fd[i * 7 + j]).abs() * typ[j];
                assert!(
                    err <= 1e-5 * row_scale + 1e-300,
                    "J[{i}][{j}] = {:e}, fd {:e}, at t = {t}, s = {s:?}",
                    jac[i * 7 + j],
                    fd[i * 7 + j]
                );
            }
        }
    }
}

// ---------------------------------------------------------- power balance

#[test]
fn power_balances_at_every_junction() {
    let chain = chain_source(20);
    for source in [
        model_file("rlc_series.bg"),
        model_file("relief_valve.bg"),
        chain,
        two_masses_source(),
    ] {
        let mut m = load(&source);
        let n = m.eq.n_states();
        let mut rng = Rng(11);
        for _ in 0..50 {
            let t = rng.range(0.0, 0.2);
            let x: Vec<f64> = (0..n)
                .map(|i| {
                    let name = &m.eq.states[i].name;
                    if name.ends_with(".e") {
                        rng.range(0.0, 2e7)
                    } else if name.starts_with("C14") || name.starts_with("C35") {
                        rng.range(-1e-3, 6e-3)
                    } else {
                        rng.range(-1.0, 1.0)
                    }
                })
                .collect();
            for (junction, sum, scale) in m.junction_power(t, &x) {
                assert!(
                    sum.abs() <= 1e-12 * scale.max(1e-300),
                    "{}: power at {junction} sums to {sum:e} (scale {scale:e})",
                    m.eq.name
                );
            }
        }
    }
}

// --------------------------------------------------------- algebraic loops

/// Se -> 1 j1 {R1} -> 0 z {R2} -> 1 j2 {R3, C}: node z between R1 (from the
/// source), R2 (to ground) and R3 in series with C.
fn loop_source(r2_law: &str) -> String {
    format!(
        "model resistive_loop
param V = 3
param R1 = 2
param R3 = 5
param Cc = 0.5
1 j1
0 z
1 j2
Se src = V
R R1 = R1
R R2 {r2_law}
R R3 = R3
C cap = Cc
bond 1: src -> j1
bond 2: j1 -> R1
bond 3: j1 -> z
bond 4: z -> R2
bond 5: z -> j2
bond 6: j2 -> R3
bond 7: j2 -> cap
"
    )
}

#[test]
fn linear_algebraic_loop() {
    let mut m = load(&loop_source("= 4"));
    assert_eq!(m.eq.loops.len(), 1, "notes: {:?}", m.eq.notes);
    assert!(m.eq.loops[0].linear);
    assert!(m.eq.notes[0].contains("algebraic loop"), "{:?}", m.eq.notes);
    let (v, r1, r2, r3, c) = (3.0, 2.0, 4.0, 5.0, 0.5);
    let iq = m.state("cap.q");
    let mut rng = Rng(5);
    for _ in 0..50 {
        let q = rng.range(-10.0, 10.0);
        let x = vec![q];
        let u = (v / r1 + q / (c * r3)) / (1.0 / r1 + 1.0 / r2 + 1.0 / r3);
        let dx = m.rhs_true_modes(0.0, &x);
        assert_close("dq/dt", dx[iq], (u - q / c) / r3, 1e-13, 1.0);
        let jac = m.dense_jacobian(0.0, &x);
        let conductance = 1.0 / r1 + 1.0 / r2 + 1.0 / r3;
        let exact = (1.0 / (c * r3 * conductance) - 1.0 / c) / r3;
        assert_close("jacobian", jac[0], exact, 1e-13, 1.0);
        for (j, sum, scale) in m.junction_power(0.0, &x) {
            assert!(sum.abs() <= 1e-12 * scale.max(1e-300), "{j}: {sum:e}");
        }
    }
}

#[test]
fn nonlinear_algebraic_loop() {
    let (g, k) = (0.25, 0.1);
    let mut m = load(&loop_source(&format!("{{ f = {g}*e + {k}*e^3 }}")));
    assert_eq!(m.eq.loops.len(), 1, "notes: {:?}", m.eq.notes);
    assert!(!m.eq.loops[0].linear);
    assert!(m.eq.notes[0].contains("Newton"), "{:?}", m.eq.notes);
    let (v, r1, r3, c) = (3.0, 2.0, 5.0, 0.5);
    let iq = m.state("cap.q");
    let mut rng = Rng(9);
    for _ in 0..50 {
        let q = rng.range(-10.0, 10.0);
        // Bisection on the node balance, decreasing in u.
        let h = |u: f64| (v - u) / r1 - (g * u + k * u * u * u) - (u - q / c) / r3;
        let (mut lo, mut hi) = (-100.0, 100.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if h(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let u = 0.5 * (lo + hi);
        let dx = m.rhs_true_modes(0.0, &[q]);
        assert_close("dq/dt", dx[iq], (u - q / c) / r3, 1e-12, 1.0);
        // d(dq/dt)/dq by the implicit function theorem.
        let du_dq = (1.0 / (c * r3)) / (1.0 / r1 + g + 3.0 * k * u * u + 1.0 / r3);
        let jac = m.dense_jacobian(0.0, &[q]);
        assert_close("jacobian", jac[0], (du_dq - 1.0 / c) / r3, 1e-12, 1.0);
    }
    assert!(m.model.take_loop_failure().is_none());
}

// ---------------------------------------------------- derivative causality

#[test]
fn two_capacitors_on_one_junction() {
    let mut m = load(
        "model parallel_c
param C1 = 2
param C2 = 3
param R = 0.5
0 z
Sf src = sin(t)
C c1 = C1
C c2 = C2
R r = R
bond 1: src -> z
bond 2: z -> c1
bond 3: z -> c2
bond 4: z -> r
",
    );
    assert_eq!(m.eq.n_states(), 1);
    assert!(
        m.eq.notes
            .iter()
            .any(|n| n.contains("derivative causality")),
        "{:?}",
        m.eq.notes
    );
    let (c1, c2, r) = (2.0, 3.0, 0.5);
    let (name, own, other) = if m.eq.state_by_name("c1.q").is_some() {
        ("c1.q", c1, c2)
    } else {
        ("c2.q", c2, c1)
    };
    let i = m.state(name);
    let mut rng = Rng(13);
    for _ in 0..50 {
        let q = rng.range(-5.0, 5.0);
        let t = rng.range(0.0, 10.0);
        let u = q / own;
        let total = t.sin() - u / r;
        let dx = m.rhs_true_modes(t, &[q]);
        assert_close("dq/dt", dx[i], total * own / (own + other), 1e-13, 1.0);
        let jac = m.dense_jacobian(t, &[q]);
        assert_close("jacobian", jac[i], -1.0 / (r * (own + other)), 1e-13, 1.0);
        for (j, sum, scale) in m.junction_power(t, &[q]) {
            assert!(sum.abs() <= 1e-12 * scale.max(1e-300), "{j}: {sum:e}");
        }
    }
}

#[test]
fn inertia_driven_by_a_flow_source() {
    let mut m = load(
        "model driven_mass
param M = 2
param K = 7
1 v
Sf src = 3*sin(t)
I mass = M
C spring = 1/K
bond 1: src -> v
bond 2: v -> mass
bond 3: v -> spring
",
    );
    assert_eq!(m.eq.n_states(), 1);
    let i = m.state("spring.q");
    let mut rng = Rng(17);
    for _ in 0..50 {
        let q = rng.range(-5.0, 5.0);
        let t = rng.range(0.0, 10.0);
        let dx = m.rhs_true_modes(t, &[q]);
        assert_close("dq/dt", dx[i], 3.0 * t.sin(), 1e-14, 1.0);
        let mut values = vec![0.0; 6];
        m.model.bond_values(t, &[q], &mut values);
        // The mass's force is M dv/dt = 3 M cos t; the source's effort is the sum.
        assert_close("e[mass]", values[2], 2.0 * 3.0 * t.cos(), 1e-14, 1.0);
        assert_close("e[src]", values[0], 6.0 * t.cos() + 7.0 * q, 1e-13, 1.0);
    }
}

fn two_masses_source() -> String {
    "model two_masses
param M1 = 2
param M2 = 3
param B = 0.7
1 v
Se force = 1 + step(1)
I m1 = M1
I m2 = M2
R damper = B
bond 1: force -> v
bond 2: v -> m1
bond 3: v -> m2
bond 4: v -> damper
"
    .to_string()
}

#[test]
fn two_rigidly_coupled_masses() {
    let mut m = load(&two_masses_source());
    assert_eq!(m.eq.n_states(), 1);
    assert_eq!(m.model.time_events, vec![1.0]);
    let (m1, m2, b) = (2.0, 3.0, 0.7);
    let (name, own, other) = if m.eq.state_by_name("m1.p").is_some() {
        ("m1.p", m1, m2)
    } else {
        ("m2.p", m2, m1)
    };
    let i = m.state(name);
    let mut rng = Rng(19);
    for _ in 0..50 {
        let p = rng.range(-5.0, 5.0);
        let t = rng.range(0.0, 2.0);
        let force = if t >= 1.0 { 2.0 } else { 1.0 };
        let dx = m.rhs_true_modes(t, &[p]);
        assert_close(
            "dp/dt",
            dx[i],
            (force - b * p / own) * own / (own + other),
            1e-13,
            1.0,
        );
        let jac = m.dense_jacobian(t, &[p]);
        assert_close("jacobian", jac[i], -b / (own + other), 1e-13, 1.0);
    }
}

// ------------------------------------------------------------------ chain

/// A chain of `n` masses coupled by parallel spring-dampers, pushed at the first.
fn chain_source(n: usize) -> String {
    let mut s =
        String::from("model chain\nparam m = 1\nparam k = 100\nparam c = 0.5\nSe push = 1\n");
    for i in 1..=n {
        s += &format!("1 v{i}\nI mass{i} = m\n");
        if i < n {
            s += &format!("0 F{i}\n1 d{i}\nC spring{i} = 1/k\nR damper{i} = c\n");
        }
    }
    s += "bond push_1: push -> v1\n";
    for i in 1..=n {
        s += &format!("bond m{i}: v{i} -> mass{i}\n");
        if i < n {
            let j = i + 1;
            s += &format!(
                "bond a{i}: v{i} -> F{i}\nbond b{i}: F{i} -> v{j}\nbond c{i}: F{i} -> d{i}\nbond s{i}: d{i} -> spring{i}\nbond r{i}: d{i} -> damper{i}\n"
            );
        }
    }
    s
}

fn chain_timings(n: usize) -> (f64, f64, f64, Equations, Model) {
    let source = chain_source(n);
    let start = Instant::now();
    let checked = bgc::check(&source);
    assert!(!checked.has_errors(), "{:#?}", checked.diagnostics);
    let front = start.elapsed().as_secs_f64();
    let graph = checked.graph.unwrap();
    let causality = checked.causality.unwrap();
    let dimensions = checked.dimensions.unwrap();
    let start = Instant::now();
    let mut sink = Sink::new();
    let eq = derive(&graph, &causality, &dimensions, &mut sink);
    let derive_time = start.elapsed().as_secs_f64();
    assert!(!sink.has_errors());
    let params = graph.param_values(&[]).unwrap();
    let start = Instant::now();
    let model = eq.compile(&params).unwrap();
    let compile_time = start.elapsed().as_secs_f64();
    assert_eq!(model.n_states, 2 * n - 1);
    (front, derive_time, compile_time, eq, model)
}

#[test]
fn chain_of_1000_masses_is_banded() {
    let (front, derive_time, compile_time, eq, _) = chain_timings(1000);
    eprintln!("chain 1000: front end {front:.3} s, derive {derive_time:.3} s, compile {compile_time:.3} s, {} IR nodes", eq.ir.len());
    let (lower, upper) = (eq.jacobian.lower, eq.jacobian.upper);
    assert!(lower <= 4 && upper <= 4, "bandwidth ({lower}, {upper})");
    assert!(eq.jacobian.entries.len() <= 8 * eq.n_states());
    assert!(eq.loops.is_empty());
}

/// Timing for the report: run with `cargo test --release --test equations chain_10000 -- --nocapture`.
#[test]
fn chain_10000_timing() {
    let (front, derive_time, compile_time, eq, mut model) = chain_timings(10000);
    let n = model.n_states;
    let x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
    let modes = vec![0i8; model.n_switches];
    let mut dx = vec![0.0; n];
    let start = Instant::now();
    for _ in 0..100 {
        model.rhs(0.0, &x, &modes, &mut dx);
    }
    let rhs_time = start.elapsed().as_secs_f64() / 100.0;
    let (ml, mu) = model.bandwidth().expect("banded");
    let mut band = vec![0.0; n * (ml + mu + 1)];
    let start = Instant::now();
    for _ in 0..100 {
        assert!(model.jacobian_band(0.0, &x, &modes, &mut band));
    }
    let jac_time = start.elapsed().as_secs_f64() / 100.0;
    eprintln!(
        "chain 10000: front end {front:.3} s, derive {derive_time:.3} s, compile {compile_time:.3} s, \
         {} IR nodes, band ({}, {}), rhs {:.1} us, banded jacobian {:.1} us",
        eq.ir.len(),
        eq.jacobian.lower,
        eq.jacobian.upper,
        rhs_time * 1e6,
        jac_time * 1e6
    );
    assert!(eq.jacobian.lower <= 4 && eq.jacobian.upper <= 4);
}

#[test]
fn chain_rhs_matches_newton() {
    let mut m = load(&chain_source(5));
    let n = m.eq.n_states();
    let mut rng = Rng(23);
    let x: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
    let dx = m.rhs_true_modes(0.0, &x);
    let v = |m: &Loaded, i: usize| x[m.state(&format!("mass{i}.p"))];
    let q = |m: &Loaded, i: usize| x[m.state(&format!("spring{i}.q"))];
    for i in 1..=5 {
        let force_left = if i == 1 {
            1.0
        } else {
            100.0 * q(&m, i - 1) + 0.5 * (v(&m, i - 1) - v(&m, i))
        };
        let force_right = if i == 5 {
            0.0
        } else {
            100.0 * q(&m, i) + 0.5 * (v(&m, i) - v(&m, i + 1))
        };
        let got = dx[m.state(&format!("mass{i}.p"))];
        assert_close(
            &format!("dp{i}"),
            got,
            force_left - force_right,
            1e-13,
            10.0,
        );
        if i < 5 {
            let got = dx[m.state(&format!("spring{i}.q"))];
            assert_close(&format!("dq{i}"), got, v(&m, i) - v(&m, i + 1), 1e-13, 1.0);
        }
    }
    let fd = m.fd_jacobian(0.0, &x, &vec![1e-5; n]);
    let jac = m.dense_jacobian(0.0, &x);
    for k in 0..n * n {
        assert_close("chain jacobian", jac[k], fd[k], 1e-7, 100.0);
    }
}

// ---------------------------------------------------------------- failures

#[test]
fn non_finite_derivative_names_the_law() {
    let mut m = load(
        "model bad_root
param C1 = 1
0 z
Sf src = 1
C tank = C1
R drain { f = sqrt(e) }
bond 1: src -> z
bond 2: z -> tank
bond 3: z -> drain
",
    );
    let modes = m.model.true_modes(0.0, &[-1.0]);
    let mut dx = [0.0];
    m.model.rhs(0.0, &[-1.0], &modes, &mut dx);
    assert!(dx[0].is_nan());
    let found = m
        .model
        .diagnose(0.0, &[-1.0], &modes)
        .expect("a culprit")
        .expect("a law");
    let origin = found.origin.clone().expect("an origin");
    assert_eq!(&*origin.name, "drain");
    let d = found.to_diagnostic();
    assert_eq!(d.code, bgc::diagnostics::codes::NON_FINITE_VALUE);
    // The Jacobian stays finite at the infinite slope of sqrt at 0.
    let jac = m.dense_jacobian(0.0, &[0.0]);
    assert!(jac.iter().all(|v| v.is_finite()), "{jac:?}");
}

// ------------------------------------------------------------ with a solver

#[test]
fn rlc_integrates_to_the_analytic_solution() {
    use bgc::runtime::solver::{integrate, Method, SolverOptions};
    let mut m = load(&model_file("rlc_series.bg"));
    let (iq, ip) = (m.state("capacitor.q"), m.state("inductor.p"));
    let t_out: Vec<f64> = (0..=20).map(f64::from).collect();
    let mut opts = SolverOptions::new(2);
    opts.method = Method::Rodas4;
    opts.rtol = 1e-10;
    opts.atol = vec![1e-12; 2];
    let mut rows = Vec::new();
    let x0 = m.model.x0.clone();
    integrate(&mut m.model, 0.0, &x0, &t_out, &opts, &mut |t, x| {
        rows.push((t, x.to_vec()));
        true
    })
    .expect("integrates");
    // q'' + q' + q = 1 from rest: q = 1 - e^(-t/2) (cos wt + sin(wt)/(2w)), w = sqrt(3)/2.
    let w = 3f64.sqrt() / 2.0;
    for (t, x) in rows {
        let q = 1.0 - (-t / 2.0).exp() * ((w * t).cos() + (w * t).sin() / (2.0 * w));
        let i = (-t / 2.0).exp() * (w * t).sin() * (0.25 / w + w);
        assert_close("q(t)", x[iq], q, 1e-7, 1.0);
        assert_close("i(t)", x[ip], i, 1e-7, 1.0);
    }
}

#[test]
fn relief_valve_integrates() {
    use bgc::runtime::solver::{integrate, Method, SolverOptions};
    let mut m = load(&model_file("relief_valve.bg"));
    let ip = m.state("C3.e");
    let t_out: Vec<f64> = (0..=30).map(|k| 0.01 * f64::from(k)).collect();
    let mut opts = SolverOptions::new(7);
    opts.method = Method::Radau5;
    opts.rtol = 1e-6;
    let x0 = m.model.x0.clone();
    opts.atol = x0
        .iter()
        .map(|v| if v.abs() > 1.0 { 1.0 } else { 1e-9 })
        .collect();
    let mut last = Vec::new();
    let stats = integrate(&mut m.model, 0.0, &x0, &t_out, &opts, &mut |_, x| {
        last = x.to_vec();
        true
    })
    .expect("integrates");
    eprintln!("relief valve to 0.3 s: P = {:.4e} Pa, {stats:?}", last[ip]);
    // After the DCV closes the pilot opens near 99.5 bar (PARAMETERS.md).
    assert!(last[ip] > 8e6 && last[ip] < 1.3e7, "P = {}", last[ip]);
}
