//! The help lines of a failed rule: a square root missing or one too many
//! (of one factor or of a product of several), a length where an area is
//! meant or an area missing, and a thermal or chemical pseudo bond graph
//! read as a power bond graph.

use super::{Reporter, UnitBook};
use crate::diagnostics::Diagnostic;
use crate::graph::{Builtin, Expr, ExprKind};
use crate::syntax::ast::{BinaryOp, UnaryOp};
use crate::units::{quantity, Dim, Q};

const LENGTH: Dim = Dim::of([0, 1, 0, 0, 0, 0, 0]);
const AREA: Dim = Dim::of([0, 2, 0, 0, 0, 0, 0]);

/// A help line for an expression of dimension `actual` where `expected` is
/// needed, from the ratio between them: a length where an area is meant, a
/// missing area. `factors` are the dimensions of the expression's factors;
/// `single` says the expression is one name or call (no product).
pub fn ratio_help(
    book: &UnitBook,
    actual: &Dim,
    expected: &Dim,
    factors: &[Dim],
    single: bool,
) -> Option<String> {
    let missing = expected.div(actual)?;
    let extra = actual.div(expected)?;
    if missing == LENGTH && factors.contains(&LENGTH) {
        return Some(
            "the two differ by a length: is a length (a diameter, a stroke) written where an area is meant?"
                .to_string(),
        );
    }
    if extra == LENGTH && factors.contains(&AREA) {
        return Some(
            "the two differ by a length: is an area written where a length is meant?".to_string(),
        );
    }
    if !missing.is_integral() || missing.is_none() {
        return None;
    }
    if single {
        if let Some(what) = quantity(&missing, None) {
            return Some(format!(
                "the two differ by a factor of {}: is a multiplication by {} {what} missing?",
                book.show(&missing),
                article(what)
            ));
        }
        let what = quantity(&extra, None)?;
        return Some(format!(
            "the two differ by a factor of {}: is a division by {} {what} missing?",
            book.show(&extra),
            article(what)
        ));
    }
    if let Some(what) = quantity(&missing, None) {
        return Some(format!(
            "the expression lacks a factor of {}: {} {what} may be missing",
            book.show(&missing),
            article(what)
        ));
    }
    let what = quantity(&extra, None)?;
    Some(format!(
        "the expression has a factor of {} too many: {} {what} may be extra",
        book.show(&extra),
        article(what)
    ))
}

pub(super) fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// Whether replacing a factor of dimension `factor` (with sign `sign`: 1 in
/// the numerator, -1 in the denominator) by its square root turns `actual`
/// into `expected`.
pub fn root_would_fix(actual: &Dim, expected: &Dim, factor: &Dim, sign: i64) -> bool {
    let half = factor.pow(Q::new(i128::from(sign), 2).unwrap_or(Q::HALF));
    half.and_then(|h| actual.div(&h)).as_ref() == Some(expected)
}

impl Reporter<'_, '_> {
    /// The help for a model that writes no units on its bonds, where a
    /// value misses its place by a power of a temperature or of an amount
    /// of substance alone: the mark of a thermal or chemical pseudo bond
    /// graph (temperature and heat flow) read as a power bond graph, in
    /// which every bond's `e*f` is a power.
    pub(super) fn pseudo_help(&self, actual: &Dim, expected: &Dim) -> Option<&'static str> {
        const TEMPERATURE: usize = 4;
        const AMOUNT: usize = 5;
        let ratio = actual.div(expected)?;
        let only = |base: usize| {
            ratio.0[base] != Q::ZERO
                && (0..ratio.0.len()).all(|j| j == base || ratio.0[j] == Q::ZERO)
        };
        if self.bond_units {
            return None;
        }
        if only(TEMPERATURE) {
            Some("every bond's effort times flow is taken as a power: for a thermal pseudo bond graph (a temperature and a heat flow), write the units on one bond, `bond 1: a -> b [K, W]`, and the bonds joined to it may carry any product")
        } else if only(AMOUNT) {
            Some("every bond's effort times flow is taken as a power: for a chemical pseudo bond graph (a concentration and a molar flow), write the units on one bond, `bond 1: a -> b [mol/m^3, mol/s]`, and the bonds joined to it may carry any product")
        } else {
            None
        }
    }

    fn memo_dim(&mut self, item: usize, node: &Expr) -> Option<Dim> {
        let form = self.rules.items[item]
            .memo
            .iter()
            .rev()
            .find(|(p, _)| std::ptr::eq(*p, node))
            .map(|(_, f)| f.clone())?;
        self.known(&form)
    }

    /// The help lines of a whole value of dimension `actual` where
    /// `expected` is needed: a square root missing or extra, an area for a
    /// length.
    pub(super) fn fix_help(
        &mut self,
        d: Diagnostic,
        item: usize,
        value: &Expr,
        actual: &Dim,
        expected: &Dim,
    ) -> Diagnostic {
        let mut factors = Vec::new();
        collect_factors(value, 1, &mut factors);
        let mut dims = Vec::new();
        let mut leaves = Vec::new();
        for &(node, sign) in &factors {
            let Some(dim) = self.memo_dim(item, node) else {
                continue;
            };
            if node.is_numbers_only() || dim.is_none() {
                continue;
            }
            if root_would_fix(actual, expected, &dim, sign) {
                let shown = self.book.show(&dim);
                return d
                    .with_secondary(node.span, format!("the square root of this ({shown})?"))
                    .with_help("a square root may be missing: with the square root of the marked factor the two sides agree");
            }
            if let ExprKind::Call(Builtin::Sqrt, args) = &node.kind {
                if let Some(inner) = self.memo_dim(item, &args[0]) {
                    if root_would_fix(actual, expected, &inner, -sign) {
                        return d
                            .with_secondary(node.span, "this square root")
                            .with_help("a square root may be one too many: without the marked one the two sides agree");
                    }
                }
            }
            if !matches!(
                node.kind,
                ExprKind::Binary(BinaryOp::Mul | BinaryOp::Div, ..) | ExprKind::Unary(..)
            ) {
                leaves.push((node, sign, dim));
            }
            dims.push(dim);
        }
        if let Some((marked, under)) = root_of_product(actual, expected, &leaves) {
            let shown = self.book.show(&under);
            let d = marked.iter().fold(d, |d, node| {
                d.with_secondary(node.span, "under the square root?")
            });
            return d.with_help(format!(
                "a square root may be missing: with the square root of the product of the marked factors ({shown}) the two sides agree"
            ));
        }
        // A single name or call has no factor to drop: the help then says
        // what it would take to multiply or divide it by.
        let single = factors.len() == 1;
        match ratio_help(self.book, actual, expected, &dims, single) {
            Some(help) => d.with_help(help),
            None => d,
        }
    }
}

/// Products of at most this many leaf factors are searched for a missing
/// square root (every subset is tried: 2^12 at most).
const MAX_LEAVES: usize = 12;

/// The smallest set of at least two leaf factors (with their sign and
/// dimension) whose product under one square root turns `actual` into
/// `expected`: `Cd*A*2*dp/rho` where `Cd*A*sqrt(2*dp/rho)` was meant marks
/// `dp` and `rho`. Returns the factors and the dimension of their product.
fn root_of_product<'e>(
    actual: &Dim,
    expected: &Dim,
    leaves: &[(&'e Expr, i64, Dim)],
) -> Option<(Vec<&'e Expr>, Dim)> {
    let n = leaves.len();
    if !(2..=MAX_LEAVES).contains(&n) {
        return None;
    }
    let want = actual.div(expected)?.pow(Q::int(2))?;
    let product = |mask: u32| {
        let mut dim = Some(Dim::NONE);
        for (i, (_, sign, d)) in leaves.iter().enumerate() {
            if mask & (1 << i) != 0 {
                dim = dim.and_then(|p| if *sign > 0 { p.mul(d) } else { p.div(d) });
            }
        }
        dim
    };
    let mut masks: Vec<u32> = (1u32..1 << n).filter(|m| m.count_ones() >= 2).collect();
    masks.sort_by_key(|m| m.count_ones());
    let mask = masks
        .into_iter()
        .find(|&m| product(m).as_ref() == Some(&want))?;
    let marked = (0..n).filter(|i| mask & (1 << i) != 0).map(|i| leaves[i].0);
    Some((marked.collect(), want))
}

/// The factors of a product or quotient, parents first, with their sign
/// (1 in the numerator, -1 in the denominator).
fn collect_factors<'e>(e: &'e Expr, sign: i64, out: &mut Vec<(&'e Expr, i64)>) {
    out.push((e, sign));
    match &e.kind {
        ExprKind::Binary(BinaryOp::Mul, a, b) => {
            collect_factors(a, sign, out);
            collect_factors(b, sign, out);
        }
        ExprKind::Binary(BinaryOp::Div, a, b) => {
            collect_factors(a, sign, out);
            collect_factors(b, -sign, out);
        }
        ExprKind::Unary(UnaryOp::Neg, a) => collect_factors(a, sign, out),
        _ => {}
    }
}
