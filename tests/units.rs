//! Units and dimensions end to end: the unit table of `docs/language.md` is
//! the library's, values written in engineering units are converted exactly,
//! the relief valve simulates the same numbers whether its parameters are
//! written in mm, g and bar or in SI, and dimensionally wrong edits of the
//! valve (a square root dropped, an area swapped for a length, a number in mm
//! read as metres) are each caught at `bgc check`, at the right span.

use bgc::diagnostics::Severity;
use bgc::units::table::UNITS;
use std::process::Command;

fn root() -> String {
    env!("CARGO_MANIFEST_DIR").to_string()
}

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", root())).expect("file exists")
}

// ------------------------------------------------------------ the table

/// The rows `| `sym` | name | in SI | prefixes |` of section 10.
fn documented_units() -> Vec<(String, String, String, bool)> {
    let text = read("docs/language.md");
    let start = text
        .find("## 10. Units and dimensions")
        .expect("section 10");
    let end = text.find("## 11. Limitations").expect("section 11");
    text[start..end]
        .lines()
        .filter_map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            if cells.len() != 6 || !cells[1].starts_with('`') {
                return None;
            }
            let symbol = cells[1].trim_matches('`').to_string();
            Some((symbol, cells[2].into(), cells[3].into(), cells[4] == "yes"))
        })
        .collect()
}

#[test]
fn the_documented_unit_table_is_the_library_table() {
    let rows = documented_units();
    let symbols: Vec<&str> = rows.iter().map(|r| r.0.as_str()).collect();
    let library: Vec<&str> = UNITS.iter().map(|u| u.symbol).collect();
    assert_eq!(
        symbols, library,
        "the table lists the units in the library's order"
    );
    for ((symbol, name, si, prefixes), entry) in rows.iter().zip(UNITS) {
        assert_eq!(name, entry.name, "{symbol}");
        assert_eq!(*prefixes, entry.prefixes, "{symbol}: prefixes");
        // `0.001 m^3`, `0.01745329252 (π/180)`, `(x + 273.15) × 1 K`.
        let si = si.rsplit('×').next().unwrap_or(si).trim();
        let (number, rest) = si.split_once(' ').unwrap_or((si, ""));
        let rest = match rest.find(')') {
            Some(i) if rest.starts_with('(') => rest[i + 1..].trim(),
            _ => rest.trim(),
        };
        let value: f64 = number
            .parse()
            .unwrap_or_else(|_| panic!("{symbol}: `{si}`"));
        let exact = entry.scale.value();
        assert!(
            (value - exact).abs() <= 1e-9 * exact.abs(),
            "{symbol}: the table says {value}, the library {exact}"
        );
        let unit = if rest.is_empty() { "1" } else { rest };
        let dim = bgc::units::parse(unit).expect("an SI unit").dim;
        assert_eq!(dim, entry.dim, "{symbol}: the table says {unit}");
        let offset = si_offset(&rows, symbol);
        assert_eq!(offset, entry.offset, "{symbol}: offset");
    }
}

fn si_offset(rows: &[(String, String, String, bool)], symbol: &str) -> Option<f64> {
    let si = &rows.iter().find(|r| r.0 == symbol)?.2;
    let inner = si.strip_prefix("(x + ")?;
    inner.split(')').next()?.parse().ok()
}

// ------------------------------------------------------------ conversions

const CONVERSIONS: &str = r#"model conversions
param Qp = 20 [L/min] "pump flow"
param yo = 2.5 [mm] "presetting"
param phi = 69 [deg] "jet angle"
param p = 3 [bar]
param V = 5 [cm^3]
param n = 1500 [rpm]
param T0 = 20 [degC]
param r = 50 [%]
param m = 80 [g]
param k = 4 [N/mm]
param L = 1 [L]
param A = pi*(2*yo)^2/4 [mm^2] "a unit on a derived value scales nothing"
0 P
Sf pump = Qp
C tank = V/p
bond 1: pump -> P
bond 2: P -> tank
output y = yo [mm]
output phi_deg = phi [deg]
output n_rpm = n [rpm]
output T_degC = T0 [degC]
output r_percent = r [%]
output m_g = m [g]
output k_N_per_mm = k [N/mm]
output L_litre = L [L]
output A_mm2 = A [mm^2]
output flow = pump.f [L/min]
sim { t_end = 1; dt = 1 }
"#;

fn params(source: &str, set: &[(&str, f64)]) -> Vec<(String, f64)> {
    let model = bgc::Model::from_source(source).unwrap_or_else(|e| panic!("{e}"));
    let warnings = model.warnings();
    assert!(warnings.is_empty(), "{warnings:#?}");
    let eqs = model.equations();
    let overrides = bgc::sim::run::Overrides {
        set: set
            .iter()
            .map(|(n, v)| bgc::sim::run::SetValue::new(n, *v))
            .collect(),
        ..Default::default()
    };
    let plan = bgc::sim::run::plan(eqs, &overrides).expect("a plan");
    eqs.definitions
        .params
        .iter()
        .map(|p| p.name.clone())
        .zip(plan.params)
        .collect()
}

fn value(params: &[(String, f64)], name: &str) -> f64 {
    params
        .iter()
        .find(|(n, _)| n == name)
        .expect("a parameter")
        .1
}

#[test]
fn values_in_engineering_units_are_converted_exactly() {
    let p = params(CONVERSIONS, &[]);
    // The float nearest to each SI value, as a careful hand would write it.
    assert_eq!(value(&p, "Qp"), 20.0 / 60_000.0);
    assert_eq!(value(&p, "yo"), 2.5e-3);
    assert_eq!(value(&p, "phi"), 69.0 * std::f64::consts::PI / 180.0);
    assert_eq!(value(&p, "p"), 3e5);
    assert_eq!(value(&p, "V"), 5e-6);
    assert_eq!(value(&p, "n"), 1500.0 * std::f64::consts::PI / 30.0);
    assert_eq!(value(&p, "T0"), 293.15);
    assert_eq!(value(&p, "r"), 0.5);
    assert_eq!(value(&p, "m"), 0.08);
    assert_eq!(value(&p, "k"), 4000.0);
    assert_eq!(value(&p, "L"), 1e-3);
    // A derived value is computed in SI from SI values; its unit is a claim.
    let area = std::f64::consts::PI * (2.0 * 2.5e-3f64).powi(2) / 4.0;
    assert!((value(&p, "A") - area).abs() <= 1e-15 * area);
}

#[test]
fn command_line_values_are_in_the_parameters_unit() {
    let p = params(CONVERSIONS, &[("yo", 3.0), ("Qp", 30.0), ("T0", 0.0)]);
    assert_eq!(value(&p, "yo"), 3e-3);
    assert_eq!(value(&p, "Qp"), 30.0 / 60_000.0);
    assert_eq!(value(&p, "T0"), 273.15);
}

#[test]
fn outputs_are_shown_in_their_units() {
    let dir = std::env::temp_dir().join(format!("bgc-units-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("conversions.bg");
    std::fs::write(&path, CONVERSIONS).expect("write");
    let (header, rows) = simulate(path.to_str().expect("a path"));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(
        header,
        "t [s],y [mm],phi_deg [deg],n_rpm [rpm],T_degC [degC],r_percent [%],m_g [g],\
         k_N_per_mm [N/mm],L_litre [L],A_mm2 [mm^2],flow [L/min]"
    );
    let area = std::f64::consts::PI * 25.0 / 4.0;
    let written = [2.5, 69.0, 1500.0, 20.0, 50.0, 80.0, 4.0, 1.0, area, 20.0];
    for row in &rows {
        for (i, w) in written.iter().enumerate() {
            let shown = row[i + 1];
            assert!(
                (shown - w).abs() <= 1e-9 * w,
                "column {}: {shown} vs {w}",
                i + 1
            );
        }
    }
}

// ------------------------------------------------------------ the valve

/// `bgc sim FILE`: the CSV header and rows.
fn simulate(path: &str) -> (String, Vec<Vec<f64>>) {
    let out = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(["sim", path])
        .current_dir(root())
        .output()
        .expect("bgc runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let mut lines = text.lines();
    let header = lines.next().expect("a header").to_string();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    (header, rows)
}

#[test]
fn the_valve_in_engineering_units_simulates_the_numbers_of_its_si_form() {
    let (header, engineering) = simulate("models/relief_valve.bg");
    let (si_header, si) = simulate("tests/units/relief_valve_si.bg");
    assert_eq!(header, "t [s],P [bar],P1 [bar],P2 [bar],x [mm],y [mm]");
    assert_eq!(si_header, "t [s],P [Pa],P1 [Pa],P2 [Pa],x [m],y [m]");
    assert_eq!(engineering.len(), si.len(), "the same output grid");
    // Each column of the valve's CSV, back in SI, is the SI file's column.
    let to_si = [1.0, 1e5, 1e5, 1e5, 1e-3, 1e-3];
    for (column, scale) in to_si.iter().enumerate() {
        let range = si.iter().map(|r| r[column].abs()).fold(0.0, f64::max);
        for (a, b) in engineering.iter().zip(&si) {
            let a = a[column] * scale;
            assert!(
                (a - b[column]).abs() <= 1e-9 * range,
                "column {column} at t = {}: {a} vs {}",
                b[0],
                b[column]
            );
        }
    }
    // The run is the valve's: the inlet pressure rises to its cracking
    // pressure (about 100 bar with yo = 2.5 mm) after the DCV closes.
    let peak = engineering.iter().map(|r| r[1]).fold(0.0, f64::max);
    assert!(
        (50.0..300.0).contains(&peak),
        "peak inlet pressure {peak} bar"
    );
}

// ------------------------------------------------------------ mutations

/// An edit of the valve that is dimensionally wrong, the code it must give,
/// and the text (inside the edit) a label of that diagnostic must be on.
struct Mutation {
    what: &'static str,
    from: &'static str,
    to: &'static str,
    code: &'static str,
    /// The label's text, found from the right inside `to`.
    at: &'static str,
    primary: bool,
}

const MUTATIONS: &[Mutation] = &[
    Mutation {
        what: "the square root of the orifice law dropped",
        from: "fn S(dp) = sqrt(2/rho)*ssqrt(dp, dp_tr)",
        to: "fn S(dp) = sqrt(2/rho)*dp",
        code: "E0082",
        at: "dp",
        primary: false,
    },
    Mutation {
        what: "the square root of the density term dropped",
        from: "fn S(dp) = sqrt(2/rho)*ssqrt(dp, dp_tr)",
        to: "fn S(dp) = 2/rho*ssqrt(dp, dp_tr)",
        code: "E0082",
        at: "2/rho",
        primary: false,
    },
    Mutation {
        what: "a diameter where the orifice area is meant",
        from: "R   R13 { f = Cd1*A1*S(e) }",
        to: "R   R13 { f = Cd1*d1*S(e) }",
        code: "E0082",
        at: "Cd1*d1*S(e)",
        primary: true,
    },
    Mutation {
        what: "an area computed from the diameter, not its square",
        from: "param As = pi*ds^2/4 [m^2]",
        to: "param As = pi*ds/4 [m^2]",
        code: "E0085",
        at: "pi*ds/4",
        primary: true,
    },
    Mutation {
        what: "a length as the modulus of the piston's TF",
        from: "TF  T8 = 1/As",
        to: "TF  T8 = 1/ds",
        code: "E0086",
        at: "1/ds",
        primary: true,
    },
    Mutation {
        // A number beside a length takes its dimension, in metres; the
        // valve writes lengths in mm, so the bare 0.2 is ambiguous: warned.
        what: "an overlap written in mm inline, read as metres",
        from: "pi*ds*(x - xo)",
        to: "pi*ds*(x - 0.2)",
        code: "W0041",
        at: "0.2",
        primary: true,
    },
    Mutation {
        what: "the jet force without its area",
        from: "m12.e = gjx*as_x*abs(h11.e)",
        to: "m12.e = gjx*abs(h11.e)",
        code: "E0082",
        at: "gjx*abs(h11.e)",
        primary: true,
    },
    Mutation {
        what: "tanh of a velocity, the smoothing velocity dropped",
        from: "tanh(f/v_eps)",
        to: "tanh(f)",
        code: "E0084",
        at: "f",
        primary: true,
    },
    Mutation {
        what: "the seat damping force without its velocity",
        from: "kr*x + fr*f } else",
        to: "kr*x + fr } else",
        code: "E0083",
        at: "fr",
        primary: true,
    },
    Mutation {
        // (`1 - As*x` for `V1 - As*x` would be read as 1 m^3 less the
        // swept volume: a number beside a quantity takes its dimension.)
        what: "a cavity law with the area where the swept volume is meant",
        from: "C   C23 { der(e) = B/(V1 - As*x)*f }",
        to: "C   C23 { der(e) = B/(V1 - As)*f }",
        code: "E0083",
        at: "As",
        primary: true,
    },
    Mutation {
        what: "a stiffness written in N where N/mm is meant",
        from: "param ky = 50 [N/mm]",
        to: "param ky = 50 [N]",
        code: "E0086",
        at: "",
        primary: true,
    },
    Mutation {
        what: "a displacement shown in bar",
        from: "output y = y [mm]",
        to: "output y = y [bar]",
        code: "E0085",
        at: "y",
        primary: true,
    },
];

#[test]
fn dimensionally_wrong_edits_of_the_valve_are_caught_where_they_are() {
    let valve = read("models/relief_valve.bg");
    let mut problems = Vec::new();
    for m in MUTATIONS {
        assert_eq!(valve.matches(m.from).count(), 1, "{}: `{}`", m.what, m.from);
        let source = valve.replacen(m.from, m.to, 1);
        let checked = bgc::check(&source);
        let codes: Vec<&str> = checked
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .map(|d| d.code.as_str())
            .collect();
        // The edit's span: `at` inside `to`, where `to` now stands.
        let to_start = source.find(m.to).expect("the edit");
        let want = if m.at.is_empty() {
            None
        } else {
            let at = to_start + m.to.rfind(m.at).expect("`at` is inside `to`");
            Some((at, at + m.at.len()))
        };
        let caught = checked.diagnostics.iter().any(|d| {
            d.code.as_str() == m.code
                && want.is_none_or(|(start, end)| {
                    d.labels.iter().any(|l| {
                        l.primary == m.primary && l.span.start() == start && l.span.end() == end
                    })
                })
        });
        if !caught {
            let shown: Vec<String> = checked
                .diagnostics
                .iter()
                .map(|d| {
                    let labels: Vec<String> = d
                        .labels
                        .iter()
                        .map(|l| format!("`{}`", &source[l.span.range()]))
                        .collect();
                    format!("{} {} at {}", d.code.as_str(), d.message, labels.join(", "))
                })
                .collect();
            problems.push(format!(
                "{}: want {} at `{}`, got\n  {}",
                m.what,
                m.code,
                m.at,
                shown.join("\n  ")
            ));
        }
        assert!(
            !codes.is_empty() || m.code.starts_with('W'),
            "{}: no error",
            m.what
        );
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn a_diameter_in_mm_without_its_unit_is_read_as_metres_and_said_so() {
    let valve = read("models/relief_valve.bg");
    let source = valve.replacen("param ds = 16 [mm]", "param ds = 16", 1);
    let checked = bgc::check(&source);
    let at = source.find("param ds = 16").expect("the edit") + "param ds = ".len();
    let warning = checked
        .diagnostics
        .iter()
        .find(|d| d.code.as_str() == "W0040")
        .expect("W0040");
    let primary = warning.labels.iter().find(|l| l.primary).expect("a label");
    assert_eq!((primary.span.start(), primary.span.end()), (at, at + 2));
    assert!(
        warning.message.contains("makes it m"),
        "{}",
        warning.message
    );
}
