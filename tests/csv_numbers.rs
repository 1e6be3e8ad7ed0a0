//! The CSV number text against its definition, `{:.10e}` (with `-0` as
//! `0`): `runtime::csv::push_number` writes most numbers without `fmt`, and
//! must write exactly the bytes `format!` writes, for every `f64`. The
//! oracle is std's formatter; the inputs are random bit patterns, random
//! numbers over the decades a model reaches, the neighbours of every power
//! of ten and of the rounding carries `9.99999999995e*`, and exact ties.

use bgc::runtime::csv::{push_number, push_scientific};

fn expected(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{:.10e}", v)
}

fn check(v: f64) {
    let mut line = String::from("x,");
    push_number(&mut line, v);
    assert_eq!(
        &line[2..],
        expected(v),
        "the text of {v:e} ({:#x})",
        v.to_bits()
    );
}

/// A 64-bit linear congruential generator (Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 ^ (self.0 >> 29)
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn neighbours(v: f64, n: u64) -> impl Iterator<Item = f64> {
    let bits = v.to_bits();
    (bits.saturating_sub(n)..=bits + n).map(f64::from_bits)
}

#[test]
fn random_bit_patterns_print_as_fmt_does() {
    let mut rng = Lcg(1);
    for _ in 0..200_000 {
        check(f64::from_bits(rng.next()));
    }
}

#[test]
fn numbers_over_the_decades_print_as_fmt_does() {
    let mut rng = Lcg(7);
    let mut fast = 0;
    let n: usize = 200_000;
    for i in 0..n {
        let e = (i % 60) as i32 - 20;
        let v = (1.0 + 9.0 * rng.unit()) * 10f64.powi(e);
        let v = if i % 2 == 0 { v } else { -v };
        check(v);
        let mut line = String::new();
        if (-12..=31).contains(&e) && push_scientific(&mut line, v) {
            fast += 1;
        }
    }
    // The path without `fmt` is the common one (it declines only near ties).
    assert!(
        fast > n * 7 / 10 * 99 / 100,
        "{fast} of {n} written without fmt"
    );
}

#[test]
fn powers_of_ten_carries_and_ties_print_as_fmt_does() {
    for e in -330..=310 {
        let p: f64 = format!("1e{e}").parse().expect("a number");
        let carry: f64 = format!("9.99999999995e{e}").parse().expect("a number");
        let below: f64 = format!("9.9999999999e{e}").parse().expect("a number");
        for v in [p, carry, below] {
            for w in neighbours(v, 40) {
                check(w);
                check(-w);
            }
        }
    }
    // Exact ties at the 11th digit (dyadic rationals), which round to even.
    for n in [
        10_000_000_000u64,
        12_345_678_901,
        99_999_999_999,
        31_415_926_535,
    ] {
        for shift in 0..12 {
            let v = (n as f64 + 0.5) * 2f64.powi(shift) / 2f64.powi(6);
            for w in neighbours(v, 3) {
                check(w);
            }
        }
    }
    for v in [
        0.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE,
        5e-324,
    ] {
        check(v);
    }
}
