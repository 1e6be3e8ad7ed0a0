//! The syntax-error corpus (issue 16): every statement of a few small valid
//! models, each token deleted, duplicated, or swapped with the next one,
//! and the statement cut short after each token.
//!
//! The models ([`WORLDS`]) hold every statement kind and form of the
//! grammar (checked by `corpus_covers_the_grammar`). Each statement is
//! split into tokens by a small tokenizer of this file, and every mutation
//! of one token is put back into its model twice: in the statement's own
//! place, between its valid neighbours, and moved to the last line of the
//! file (a statement cut short then ends the file, without a final
//! newline). Every check must return within [`HANG`]. A mutation that leaves the model valid, or valid in syntax with an
//! error of a later stage, needs nothing more than `bgc::check` not
//! panicking. A mutation that is a syntax error must give:
//!
//! - **one error, on the mutated statement**: exactly one diagnostic, whose
//!   primary label starts and ends on a line of the mutated statement (its
//!   only line, or the lines of a block written over several lines), never
//!   past the end of the file. A secondary label may also name the first
//!   word of the line after the statement (`` `bond` starts the next
//!   statement``), and nothing else outside it. There is no exception for
//!   constructs that run on (an unclosed `(`, `{` or `"`): the front end
//!   reports them where they open or where the statement was cut short,
//!   which is always on the statement's own lines, so a rule that allowed
//!   later lines would only let errors drift;
//! - **a message that names what is expected** ([`judge`]): either
//!   `expected LIST, found X` or `expected LIST after ...`, where every item
//!   of `LIST` is a construct of the language (`` `:` ``, a name, an
//!   expression, an operator, `` `->` ``, ... from [`EXPECTABLE`]); or one
//!   of the messages that name the slip itself (`this `(` is never closed`,
//!   `the expression ends with `*`: its right operand is missing`, `` `as`
//!   is a reserved word``, `expected the end of the statement`). Never a
//!   bare "syntax error" nor "something else"; and when the mutated line
//!   still starts with a statement word (`param`, `bond`, `R`, `0`, ...),
//!   the statement was recognisably begun, so an error after that word may
//!   not say only "expected a statement".

use bgc::diagnostics::Diagnostic;
use bgc::syntax::ast::{ElementBody, Item};
use std::collections::BTreeSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

/// Small valid models. A statement starts at a line that begins with a
/// letter or a digit; indented lines and lines starting with `}` continue it.
const WORLDS: &[(&str, &str)] = &[
    // The worlds' parameters and signals carry no unit: their expressions
    // are there for their tokens, not their physics, so each model is taken
    // as SI and its dimensions are not checked (`tests/units.rs` and
    // `tests/ui/units/` test the check; units on outputs only display).
    // The forms `param` and `let` with a unit are in the `reserved` world.
    (
        "rlc",
        r#"model corpus_rlc "a series RLC circuit"
param V = 12 "source voltage"
param R0 = 2*V/(1 + V^2) - -0.5
fn half(x, y) = x/2 + 0*y "half of x"
fn zero() = 0
1 loop "the loop current"
Se source = V*step(0.1)
R resistor = R0
I inductor { f = p/half(2, 1) }
C capacitor { e = q/1e-3 + zero() }
bond 1: source ->| loop "power in"
bond 2: loop -> resistor
bond 3: loop ->| inductor
bond cap: loop |-> capacitor
let i = inductor.f "loop current"
init capacitor.q = -1e-3
init inductor.p = .5
output vc = if e[cap] > 0.5 { 1 } else if !(i < 0 || f[2] >= 1) { -e[3] } else { capacitor.e } [V] "clipped"
sim { t_end = 5.; dt = 0.01, solver = radau5 }
"#,
    ),
    (
        "hydraulic",
        r#"model corpus_hydraulic
param A = 2e-4
param kv = 1e-7
0 P "pressure"
1 xdot
Sf pump { f = 1e-4*ramp(0, 0.5) }
C chamber { der(e) = 1e9/1e-5*f }
R orifice { f = kv*sign(e)*sqrt(abs(e)) } "to tank"
TF piston = 1/A
I mass { der(f) = e/0.08 }
C spring = 1/4e3
R friction { e = 10*tanh(f/1e-3) }
MSe preload = -0.1*x*gate
bond 1: pump |-> P
bond 2: P -> chamber
bond 3: P -> orifice
bond 4: P -> piston
bond 5: piston -> xdot
bond 6: xdot -> mass
bond 7: xdot -> spring
bond 8: xdot -> friction
bond 9: preload -> xdot
let x = spring.q
let gate = (x == 0) + (x != 1)*(x <= 2.5E3) && P.e > 0
init chamber.e = 1e5
init mass.f = 0
output p = P.e [Pa] "chamber pressure"
output v = xdot.f
sim { t_end = 1 dt = 1e-3; rtol = 1e-6; atol = 1e-8; max_step = 0.1 }
"#,
    ),
    (
        "motor",
        r#"model corpus_motor
Se battery { e = 12 }
1 i
R winding = 1
GY motor = 0.05
1 w
I rotor = 1e-4
MSf drive = 1e-3*w.f
0 n
R load = 1
MSe push { e = 2*i.f }
MTF gear = 1 + rotor.p^2
I wheel = 2
MSf src { f = n.e }
MGY gyr = 2 + e[7]
I inert = 1
bond 1: battery -> i
bond 2: i -> winding
bond 3: i -> motor
bond 4: motor -> w
bond 5: w -> rotor
bond 6: drive -> n
bond 7: n -> load
bond 8: push -> gear
bond 9: gear -> wheel
bond 10: src -> gyr
bond 11: gyr -> inert
"#,
    ),
    (
        "multiport",
        r#"model corpus_multiport
param Cds = 0.65
Se supply = 1e6
0 P
1 xdot
I piston = 0.08
R Rx(h, m) {
    h.f = Cds*1e-6*sign(h.e)*sqrt(abs(h.e))
    m.e = 0.8*1e-6*abs(h.e)
} "piston restriction"
Sf in1 = 1e-5
Sf in2 = 2e-5
C tank(a, b) { a.e = (a.q + b.q)/1e-9; b.e = (a.q + b.q)/1e-9 }
0 Q
R drain = 1e9
bond 1: supply -> P
bond 2: P -> Rx.h
bond 3: xdot -> Rx.m
bond 4: xdot -> piston
bond 5: in1 -> Q
bond 6: Q -> tank.a
bond 7: Q -> drain
bond 8: in2 -> tank.b
init tank.a.q = 0
output jet = Rx.m.e [N]
"#,
    ),
    (
        "inputs",
        r#"model corpus_inputs
table push = [0, 0; 0.5, -1; 1.2, 1] [N] "force profile"
table stiff = [-1, 3; 0, 1; 1, 2.5] cubic
table flow = csv("pump.csv", "dp", 2) linear [m^3/s] "pump curve"
1 j
MSe force = push(t - 0.1) + flow(0)*stiff(0)
I mass = 1
bond 1: force -> j
bond 2: j -> mass
stop when mass.f > 1 && t >= 0.5
sim { t_start = -1; t_end = 2 }
"#,
    ),
    (
        "reserved",
        r#"model corpus_reserved
param k = 100 [N/m] "stiffness"
let x = 2*k [N/m]
submodel Pipe(a, b) { 0 J }
use Pipe as p1
"#,
    ),
];

/// The worlds whose check is clean; the others (reserved constructs, a
/// table's file that `bgc::check` cannot read) only parse.
const CHECKS_CLEAN: &[&str] = &["rlc", "hydraulic", "motor", "multiport"];

// ------------------------------------------------------------------ tokens

/// One token of a statement and the blanks written before it.
#[derive(Clone, Debug, PartialEq)]
struct Token {
    text: String,
    gap: String,
}

/// Splits a statement into tokens: names, numbers, operators (the longest
/// of the grammar's), punctuation, and the text of a description or of a
/// unit or bond index as one token between its delimiters.
fn tokenize(statement: &str) -> Vec<Token> {
    const OPERATORS: &[&str] = &[
        "|->", "->|", "->", "||", "&&", "==", "!=", "<=", ">=", "<", ">", "+", "-", "*", "/", "^",
        "!", "=", ":", ";", ",", ".", "(", ")", "{", "}", "[", "]", "\"",
    ];
    let bytes = statement.as_bytes();
    let mut tokens = Vec::new();
    let mut gap_start = 0;
    let mut i = 0;
    let push = |tokens: &mut Vec<Token>, gap_start: usize, start: usize, end: usize| {
        tokens.push(Token {
            text: statement[start..end].to_string(),
            gap: statement[gap_start..start].to_string(),
        });
    };
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        if c.is_ascii_digit() || (c == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    i = j;
                    while i < bytes.len() && bytes[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
        } else {
            let op = OPERATORS
                .iter()
                .find(|op| statement[i..].starts_with(**op))
                .unwrap_or_else(|| panic!("no token at {:?}", &statement[i..]));
            i += op.len();
            // A table's points, `= [x, y; ...]`, are tokens like any others.
            let points = c == b'[' && tokens.last().is_some_and(|t: &Token| t.text == "=");
            push(&mut tokens, gap_start, start, i);
            gap_start = i;
            // The text of a description, unit or bond index: one token.
            let close = match c {
                b'"' => Some('"'),
                b'[' if !points => Some(']'),
                _ => None,
            };
            if let Some(close) = close {
                let end = statement[i..]
                    .find(close)
                    .map_or(statement.len(), |n| i + n);
                if end > i {
                    push(&mut tokens, gap_start, i, end);
                }
                gap_start = end;
                i = end;
                // The closing quote, which opens nothing.
                if close == '"' && i < bytes.len() {
                    push(&mut tokens, gap_start, i, i + 1);
                    i += 1;
                    gap_start = i;
                }
            }
            continue;
        }
        push(&mut tokens, gap_start, start, i);
        gap_start = i;
    }
    tokens
}

/// Whether two tokens written side by side would read as one.
fn would_merge(left: &str, right: &str) -> bool {
    let (Some(a), Some(b)) = (left.chars().last(), right.chars().next()) else {
        return false;
    };
    let word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let operator = |c: char| "-|><=!&".contains(c);
    (word(a) || a == '.') && (word(b) || b == '.') || operator(a) && operator(b)
}

/// A mutated statement: the tokens in their new order, each with the index
/// it had in the original. Returns the text and, for each token, its byte
/// range in it and whether a blank was put before it to keep it apart.
fn render(tokens: &[Token], order: &[usize]) -> (String, Vec<(usize, usize, bool)>) {
    let mut text = String::new();
    let mut spans = Vec::new();
    for (k, &index) in order.iter().enumerate() {
        let token = &tokens[index];
        let mut blank = false;
        if k > 0 {
            let previous = order[k - 1];
            // An adjacency of the original keeps its blanks; a new one
            // takes the right token's own, and a blank if the two would
            // read as one token.
            if previous + 1 == index || token.gap.contains('\n') {
                text.push_str(&token.gap);
            } else if token.gap.is_empty() && would_merge(&tokens[previous].text, &token.text) {
                text.push(' ');
                blank = true;
            } else {
                text.push_str(&token.gap);
            }
        }
        let start = text.len();
        text.push_str(&token.text);
        spans.push((start, text.len(), blank));
    }
    (text, spans)
}

/// What a mutation did, for the failure report.
fn describe(kind: &str, tokens: &[Token], i: usize) -> String {
    match kind {
        "swap" => format!("swap `{}` `{}`", tokens[i].text, tokens[i + 1].text),
        _ => format!("{kind} `{}`", tokens[i].text),
    }
}

/// One mutation of a statement.
struct Mutation {
    /// What was done, for the failure report.
    what: String,
    /// The mutated statement.
    text: String,
    /// For a deletion: the token deleted and the gap it left, as a byte
    /// range of `text` (from the end of the token before to the start of
    /// the token after).
    deleted: Option<(String, usize, usize)>,
    /// Where the text stops being a prefix of a valid statement: no error
    /// can be found before it (the end of the token before a deletion or a
    /// swap, the end of the first copy of a duplicate).
    changed_at: usize,
    /// The statement was cut short: put last, it ends the file, without a
    /// final newline (a file cut short).
    truncated: bool,
}

/// Every mutation of one token of `statement`, without repeats and without
/// the statement itself.
fn mutations(statement: &str) -> Vec<Mutation> {
    let tokens = tokenize(statement);
    let n = tokens.len();
    let mut seen = BTreeSet::new();
    seen.insert(statement.to_string());
    let mut out = Vec::new();
    let mut add = |what: String, order: Vec<usize>, deleted: Option<usize>, changed: usize| {
        let (text, spans) = render(&tokens, &order);
        if !seen.insert(text.clone()) {
            return;
        }
        // `changed` is the first position of `order` that differs (a
        // duplicate's copy); the prefix ends with the token before it.
        let changed_at = if changed == 0 {
            0
        } else {
            spans[changed - 1].1
        };
        // A deletion that had to leave a blank (`w.f` to `w f`, not the
        // name `wf`) did more than delete: it has no oracle.
        let deleted = deleted
            .filter(|&i| spans.get(i).is_none_or(|s| !s.2))
            .map(|i| {
                let from = if i == 0 { 0 } else { spans[i - 1].1 };
                let to = spans.get(i).map_or(text.len(), |s| s.0);
                (tokens[i].text.clone(), from, to)
            });
        out.push(Mutation {
            truncated: what.starts_with("truncate"),
            what,
            text,
            deleted,
            changed_at,
        });
    };
    for i in 0..n {
        add(
            describe("delete", &tokens, i),
            (0..n).filter(|&k| k != i).collect(),
            Some(i),
            i,
        );
        let mut order: Vec<usize> = (0..n).collect();
        order.insert(i + 1, i);
        add(describe("duplicate", &tokens, i), order, None, i + 1);
        if i + 1 < n {
            let mut order: Vec<usize> = (0..n).collect();
            order.swap(i, i + 1);
            add(describe("swap", &tokens, i), order, None, i);
        }
        // Cut short after token `i`: a statement left unfinished.
        if i + 1 < n {
            add(
                describe("truncate after", &tokens, i),
                (0..=i).collect(),
                None,
                i + 1,
            );
        }
    }
    out
}

// -------------------------------------------------------------- statements

/// The statements of a world, each as its text (lines joined by `\n`).
fn statements(world: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for line in world.lines() {
        let continues = line.starts_with([' ', '\t', '}']);
        match out.last_mut() {
            Some(last) if continues => {
                last.push('\n');
                last.push_str(line);
            }
            _ => out.push(line.to_string()),
        }
    }
    out
}

/// The words that start a statement.
fn starts_statement(word: &str) -> bool {
    const WORDS: &[&str] = &[
        "model", "param", "fn", "let", "bond", "init", "output", "sim", "submodel", "use", "table",
        "stop", "Se", "Sf", "MSe", "MSf", "C", "I", "R", "TF", "GY", "MTF", "MGY", "0", "1",
    ];
    WORDS.contains(&word)
}

// ---------------------------------------------------------------- the rule

/// The constructs a syntax error may say were expected.
const EXPECTABLE: &[&str] = &[
    "`:`",
    "`=`",
    "`,`",
    "`;`",
    "`(`",
    "`)`",
    "`{`",
    "`}`",
    "`]`",
    "`\"`",
    "`else`",
    "`as`",
    "`->`, `|->` or `->|`",
    "`->`",
    "a name",
    "an expression",
    "an operator",
    "a statement",
    "a unit in brackets",
    "a description in quotes",
    "a law such as `f = ...`",
    "a number",
    "a bond variable like `e[3]`",
    "a port list",
    "a bond number or name",
    "a junction or element name",
    "a port name",
    "a setting such as `t_end = 1`",
    "an argument name",
    "`e`, `f`, `q` or `p`",
    "end of file",
    "the end of the statement",
    "`when`",
    "the points `[x, y; ...]` or `csv(\"file.csv\", ...)`",
    "a point `x, y`",
    "a column: its header in quotes or its number",
    "`linear` or `cubic`",
];

/// The reserved words of the language.
const RESERVED: &[&str] = &[
    "model", "param", "fn", "let", "bond", "init", "output", "sim", "submodel", "use", "as", "if",
    "else", "der",
];

/// The names under which a deleted token may be expected where it was.
fn names_for(token: &str) -> Vec<&'static str> {
    let first = token.chars().next().unwrap_or(' ');
    if first.is_ascii_alphabetic() || first == '_' {
        let mut names = vec![
            "a name",
            "an expression",
            "a statement",
            "a law such as `f = ...`",
            "a junction or element name",
            "a bond number or name",
            "a port name",
            "a setting such as `t_end = 1`",
            "an argument name",
            "`e`, `f`, `q` or `p`",
        ];
        match token {
            "else" => names.push("`else`"),
            "as" => names.push("`as`"),
            "when" => names.push("`when`"),
            "csv" => names.push("the points `[x, y; ...]` or `csv(\"file.csv\", ...)`"),
            "linear" | "cubic" => names.push("`linear` or `cubic`"),
            _ => {}
        }
        return names;
    }
    if first.is_ascii_digit() || first == '.' && token.len() > 1 {
        return vec![
            "an expression",
            "a number",
            "a statement",
            "a bond number or name",
            "a port name",
        ];
    }
    match token {
        "->" | "|->" | "->|" => vec!["`->`, `|->` or `->|`", "`->`"],
        "+" | "*" | "/" | "^" | "<" | ">" | "<=" | ">=" | "==" | "!=" | "&&" | "||" => {
            vec!["an operator"]
        }
        "-" | "!" => vec!["an operator", "an expression"],
        "[" => vec![
            "a unit in brackets",
            "the points `[x, y; ...]` or `csv(\"file.csv\", ...)`",
        ],
        "\"" => vec!["a description in quotes", "`\"`"],
        ":" => vec!["`:`"],
        "=" => vec!["`=`"],
        "," => vec!["`,`"],
        ";" => vec!["`;`"],
        "(" => vec!["`(`"],
        ")" => vec!["`)`"],
        "{" => vec!["`{`"],
        "}" => vec!["`}`"],
        "]" => vec!["`]`"],
        "." => vec!["`.`"],
        _ => vec![],
    }
}

/// The items of `a, b or c`; an item may hold `,` or `or` itself (`a bond
/// number or name`), so known items are taken whole.
fn split_list(list: &str) -> Vec<&str> {
    let mut items: Vec<&str> = Vec::new();
    let mut remaining = list;
    while !remaining.is_empty() {
        let known = EXPECTABLE
            .iter()
            .filter(|e| {
                let rest = remaining.strip_prefix(**e);
                rest.is_some_and(|r| r.is_empty() || r.starts_with(", ") || r.starts_with(" or "))
            })
            .max_by_key(|e| e.len());
        let item = known.copied().unwrap_or_else(|| {
            let end = [remaining.find(", "), remaining.find(" or ")]
                .into_iter()
                .flatten()
                .min()
                .unwrap_or(remaining.len());
            &remaining[..end]
        });
        items.push(item);
        remaining = &remaining[item.len()..];
        remaining = remaining
            .strip_prefix(", ")
            .or_else(|| remaining.strip_prefix(" or "))
            .unwrap_or(remaining);
    }
    items
}

/// The part of a line before a comment, outside quotes and brackets.
fn code(line: &str) -> &str {
    let (mut quoted, mut bracketed) = (false, false);
    for (i, c) in line.char_indices() {
        match c {
            '"' if !bracketed => quoted = !quoted,
            '[' if !quoted => bracketed = true,
            ']' if !quoted => bracketed = false,
            '#' if !quoted && !bracketed => return &line[..i],
            _ => {}
        }
    }
    line
}

/// How many more `open` than `close` the text has, outside descriptions and
/// units.
fn unbalanced(text: &str, open: char, close: char) -> i64 {
    let (mut quoted, mut bracketed, mut depth) = (false, false, 0);
    for c in text.chars() {
        match c {
            '"' if !bracketed => quoted = !quoted,
            '[' if !quoted => bracketed = true,
            ']' if !quoted => bracketed = false,
            c if c == open && !quoted && !bracketed => depth += 1,
            c if c == close && !quoted && !bracketed => depth -= 1,
            _ => {}
        }
    }
    depth
}

/// A diagnostic of one mutant, with what the rule needs to judge it.
struct Judged<'a> {
    text: &'a str,
    /// The mutated statement's byte range.
    statement: (usize, usize),
    message: &'a str,
    /// The primary label's range.
    primary: (usize, usize),
    /// The mutated line starts with a statement word and the error is
    /// after it.
    begun: bool,
    deleted: Option<&'a (String, usize, usize)>,
    /// `Mutation::changed_at`, in `text`.
    changed_at: usize,
}

impl Judged<'_> {
    /// Whether the message names what was expected, and says it truly.
    fn judge(&self) -> Result<(), String> {
        let statement = &self.text[self.statement.0..self.statement.1];
        let labelled = &self.text[self.primary.0..self.primary.1];
        let line_end = self.text[self.primary.0..]
            .find('\n')
            .map_or(self.text.len(), |i| self.primary.0 + i);
        let message = self.message;
        if message.contains("this `(` is never closed") {
            return (labelled == "(" && unbalanced(statement, '(', ')') > 0)
                .then_some(())
                .ok_or_else(|| "a `(` said to be unclosed is closed".into());
        }
        if message.contains("this `{` is never closed") {
            return (labelled == "{" && unbalanced(statement, '{', '}') > 0)
                .then_some(())
                .ok_or_else(|| "a `{` said to be unclosed is closed".into());
        }
        if let Some(rest) = message.strip_prefix("the expression ends with `") {
            let operator = rest.split('`').next().unwrap_or("");
            let after = &self.text[self.primary.1..line_end];
            return (labelled == operator && code(after).trim().is_empty())
                .then_some(())
                .ok_or_else(|| "the operator is not at the end of its line".into());
        }
        if message == "this unit is never closed" {
            let line = &self.text[self.primary.0..line_end];
            return (labelled == "[" && !line.contains(']'))
                .then_some(())
                .ok_or_else(|| "the unit is closed".into());
        }
        if message == "this description is never closed" {
            let line = &self.text[self.primary.0..line_end];
            return (labelled == "\"" && !line[1..].contains('"'))
                .then_some(())
                .ok_or_else(|| "the description is closed".into());
        }
        // The slips above may point back at what they name (the `(` that
        // is never closed); any other error is never before the first
        // token changed.
        if self.primary.0 < self.changed_at {
            return Err("the error is before the first token changed".into());
        }
        if let Some(word) = message.strip_suffix("` is a reserved word and cannot be a name") {
            let word = word.trim_start_matches('`');
            return (RESERVED.contains(&word) && labelled == word)
                .then_some(())
                .ok_or_else(|| "not a reserved word".into());
        }
        let Some(rest) = message.strip_prefix("expected ") else {
            return Err("not an `expected ...` message".into());
        };
        let (list, tail) = match (rest.find(", found "), rest.find(" after `")) {
            (Some(i), _) | (None, Some(i)) => (&rest[..i], &rest[i..]),
            (None, None) => return Err("neither `found` nor `after`".into()),
        };
        self.check_place(tail)?;
        let items = split_list(list);
        if let Some(bad) = items.iter().find(|i| !EXPECTABLE.contains(i)) {
            return Err(format!("`{bad}` is not a construct of the language"));
        }
        if self.begun && items == ["a statement"] {
            return Err("only \"a statement\" inside a statement that was begun".into());
        }
        // Where a token was deleted, it is among what was expected there.
        if let Some((token, from, to)) = self.deleted {
            let (from, to) = (self.statement.0 + from, self.statement.0 + to);
            let names = names_for(token);
            if (from..=to).contains(&self.primary.0) && !items.iter().any(|i| names.contains(i)) {
                return Err(format!("`{token}` was deleted here, but is not named"));
            }
        }
        Ok(())
    }

    /// `found X` names what is at the label; `after `X`` what is before it.
    fn check_place(&self, tail: &str) -> Result<(), String> {
        let at = &self.text[self.primary.0..];
        if let Some(found) = tail.strip_prefix(", found ") {
            let ok = match found {
                "end of file" => at.trim().is_empty(),
                "end of line" => at.starts_with(['\n', '\r']),
                _ => {
                    let shown = found.trim_matches('`');
                    !shown.trim().is_empty() && at.starts_with(shown)
                }
            };
            return ok.then_some(()).ok_or_else(|| {
                format!(
                    "found {found}, but the label is on {:?}",
                    &at[..at.len().min(8)]
                )
            });
        }
        let token = tail
            .strip_prefix(" after `")
            .and_then(|t| t.strip_suffix('`'))
            .unwrap_or("");
        let before = self.text[..self.primary.0].trim_end();
        (!token.is_empty() && before.ends_with(token))
            .then_some(())
            .ok_or_else(|| {
                format!(
                    "`after {token}`, but the label follows {:?}",
                    &before[before.len().saturating_sub(8)..]
                )
            })
    }
}

/// The line of byte `at` (0-based).
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count()
}

/// A model with one statement mutated, and where that statement stands.
struct Mutant<'m> {
    text: String,
    /// The first and last line of the mutated statement.
    lines: (usize, usize),
    /// The byte range of the mutated statement.
    range: (usize, usize),
    mutation: &'m Mutation,
}

impl Mutant<'_> {
    /// `before`, then the mutated statement, then `after`.
    fn new<'m>(before: &[String], mutation: &'m Mutation, after: &[String]) -> Mutant<'m> {
        let mut text = String::new();
        for line in before {
            text.push_str(line);
            text.push('\n');
        }
        let start = text.len();
        let first = line_of(&text, start);
        text.push_str(&mutation.text);
        let end = text.len();
        if !(after.is_empty() && mutation.truncated) {
            text.push('\n');
        }
        for line in after {
            text.push_str(line);
            text.push('\n');
        }
        Mutant {
            lines: (first, first + mutation.text.matches('\n').count()),
            range: (start, end),
            text,
            mutation,
        }
    }

    /// What is wrong with the diagnostics of this mutant, if anything.
    fn fault(&self, diagnostics: &[Diagnostic]) -> Option<String> {
        if diagnostics.len() != 1 {
            return Some(format!("{} diagnostics, expected 1", diagnostics.len()));
        }
        let d = &diagnostics[0];
        let Some(primary) = d.labels.iter().find(|l| l.primary) else {
            return Some("no primary label".into());
        };
        let len = self.text.len();
        let last_line = line_of(&self.text, len.saturating_sub(1));
        for label in &d.labels {
            let (start, end) = (label.span.start(), label.span.end());
            if end > len || start > end {
                return Some(format!("label {start}..{end} past the end ({len})"));
            }
            let lines = (line_of(&self.text, start), line_of(&self.text, end));
            if lines.1 > last_line {
                return Some(format!("label on line {}, past the end", lines.1 + 1));
            }
            if self.lines.0 <= lines.0 && lines.1 <= self.lines.1 {
                continue;
            }
            if label.primary {
                return Some(format!(
                    "primary label on line {}, the statement is on {}",
                    lines.0 + 1,
                    self.lines.0 + 1
                ));
            }
            // A secondary label may name the first word of the next line.
            let next_line = self.range.1 + 1;
            let first_word = self.text[next_line.min(len)..]
                .find(|c: char| !c.is_whitespace())
                .map(|i| next_line + i);
            if lines.0 != self.lines.1 + 1 || Some(start) != first_word {
                return Some(format!("secondary label on line {}", lines.0 + 1));
            }
        }
        let first = tokenize(&self.mutation.text);
        let begun = first.first().is_some_and(|t| {
            starts_statement(&t.text) && primary.span.start() >= self.range.0 + t.text.len()
        });
        Judged {
            text: &self.text,
            statement: self.range,
            message: &d.message,
            primary: (primary.span.start(), primary.span.end()),
            begun,
            deleted: self.mutation.deleted.as_ref(),
            changed_at: self.range.0 + self.mutation.changed_at,
        }
        .judge()
        .err()
    }
}

/// Counts of one run of the corpus.
#[derive(Default)]
struct Tally {
    mutations: usize,
    syntax_errors: usize,
    failures: Vec<String>,
    /// The longest check of one mutant, and what the mutant was.
    slowest: (Duration, String),
}

/// The longest a check of one small mutant may take. It is no speed target
/// (a check takes well under a millisecond): it catches a front end that
/// backtracks without bound, with room for a loaded machine.
const HANG: Duration = Duration::from_secs(2);

const SYNTAX_CODES: &[&str] = &["E0001", "E0002", "E0023", "E0025"];

/// Checks one mutant.
fn run(mutant: &Mutant, what: &str, tally: &mut Tally) {
    tally.mutations += 1;
    let started = Instant::now();
    let checked = catch_unwind(AssertUnwindSafe(|| bgc::check(&mutant.text)));
    let took = started.elapsed();
    if took > tally.slowest.0 {
        tally.slowest = (took, what.to_string());
    }
    if took > HANG {
        tally.failures.push(format!("{what}: took {took:?}"));
    }
    let Ok(checked) = checked else {
        tally
            .failures
            .push(format!("{what}: panicked\n{}", mutant.text));
        return;
    };
    let syntax = checked
        .diagnostics
        .iter()
        .any(|d| SYNTAX_CODES.contains(&d.code.as_str()));
    if !syntax {
        return;
    }
    tally.syntax_errors += 1;
    // `CORPUS_SHOW=1` prints every mutant's messages, to read them.
    if std::env::var_os("CORPUS_SHOW").is_some() {
        for d in &checked.diagnostics {
            let at = d.position();
            let line = line_of(&mutant.text, at);
            println!(
                "{what}\n    {}\n    {}:{} {}",
                mutant.mutation.text,
                if line == mutant.lines.0 { "=" } else { "~" },
                at - mutant.text[..at].rfind('\n').map_or(0, |i| i + 1),
                d.message
            );
        }
    }
    if let Some(fault) = mutant.fault(&checked.diagnostics) {
        let shown: Vec<String> = checked
            .diagnostics
            .iter()
            .map(|d| {
                let at = d.position();
                format!(
                    "{} {} (line {})",
                    d.code,
                    d.message,
                    line_of(&mutant.text, at) + 1
                )
            })
            .collect();
        tally.failures.push(format!(
            "{what}: {fault}\n    line {}: {}\n    {}",
            mutant.lines.0 + 1,
            mutant.mutation.text,
            shown.join("\n    ")
        ));
    }
}

/// Runs every mutation of every statement of the world `name`.
fn corpus(name: &str) -> Tally {
    let (_, world) = WORLDS.iter().find(|(n, _)| *n == name).expect("a world");
    let statements = statements(world);
    let mut tally = Tally::default();
    for (k, statement) in statements.iter().enumerate() {
        let others: Vec<String> = statements
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(_, s)| s.clone())
            .collect();
        for mutation in mutations(statement) {
            let what = format!("{name}: {} in `{statement}`", mutation.what);
            let in_place = Mutant::new(&statements[..k], &mutation, &statements[k + 1..]);
            run(&in_place, &what, &mut tally);
            if k + 1 < statements.len() {
                let at_end = Mutant::new(&others, &mutation, &[]);
                run(&at_end, &format!("{what} (last line)"), &mut tally);
            }
        }
    }
    tally
}

fn assert_corpus(name: &str) {
    let tally = corpus(name);
    println!(
        "{name}: {} mutated models, {} with a syntax error, {} failures; slowest {:?} ({})",
        tally.mutations,
        tally.syntax_errors,
        tally.failures.len(),
        tally.slowest.0,
        tally.slowest.1
    );
    assert!(tally.syntax_errors > 0, "the corpus found no syntax error");
    if !tally.failures.is_empty() {
        // `CORPUS_ALL=1` shows every failure, not only the first 40.
        let limit = if std::env::var_os("CORPUS_ALL").is_some() {
            usize::MAX
        } else {
            40
        };
        let shown: Vec<&str> = tally
            .failures
            .iter()
            .take(limit)
            .map(String::as_str)
            .collect();
        panic!(
            "{} of {} syntax errors break the rule:\n{}",
            tally.failures.len(),
            tally.syntax_errors,
            shown.join("\n")
        );
    }
}

#[test]
fn corpus_rlc() {
    assert_corpus("rlc");
}

#[test]
fn corpus_hydraulic() {
    assert_corpus("hydraulic");
}

#[test]
fn corpus_motor() {
    assert_corpus("motor");
}

#[test]
fn corpus_multiport() {
    assert_corpus("multiport");
}

#[test]
fn corpus_inputs() {
    assert_corpus("inputs");
}

#[test]
fn corpus_reserved() {
    assert_corpus("reserved");
}

// ----------------------------------------------------------- the corpus

/// Each world is valid (the clean ones check without a diagnostic), and
/// the tokenizer gives back each statement exactly.
#[test]
fn worlds_are_valid() {
    for (name, world) in WORLDS {
        let checked = bgc::check(world);
        let diagnostics: Vec<String> = checked
            .diagnostics
            .iter()
            .map(|d| format!("{} {}", d.code, d.message))
            .collect();
        if CHECKS_CLEAN.contains(name) {
            assert!(diagnostics.is_empty(), "{name}: {diagnostics:?}");
        } else {
            assert!(
                !diagnostics.iter().any(|d| SYNTAX_CODES.contains(&&d[..5])),
                "{name}: {diagnostics:?}"
            );
        }
        for statement in statements(world) {
            let tokens = tokenize(&statement);
            let order: Vec<usize> = (0..tokens.len()).collect();
            assert_eq!(render(&tokens, &order).0, statement);
        }
    }
}

/// The worlds hold every statement kind and form, every element kind with
/// a value and (but for TF and GY) a law block, and every token of the
/// grammar.
#[test]
fn corpus_covers_the_grammar() {
    let mut forms = BTreeSet::new();
    let mut tokens = BTreeSet::new();
    for (_, world) in WORLDS {
        for statement in statements(world) {
            tokens.extend(tokenize(&statement).into_iter().map(|t| t.text));
        }
        let model = bgc::syntax::parse(world, &mut bgc::diagnostics::Sink::new());
        for item in model.items {
            forms.extend(item_forms(&item));
        }
    }
    let mut required: Vec<String> = [
        "model",
        "model with description",
        "param",
        "param with unit",
        "param with description",
        "fn",
        "fn without arguments",
        "fn with description",
        "let",
        "let with unit",
        "let with description",
        "junction 0",
        "junction 1",
        "junction with description",
        "multiport",
        "multiport law",
        "rate law",
        "element with description",
        "bond",
        "bond named",
        "bond with description",
        "bond stroke tail",
        "bond stroke head",
        "bond to a port",
        "init",
        "init of a port",
        "output",
        "output with unit",
        "output with description",
        "sim",
        "submodel",
        "use",
        "table",
        "table cubic",
        "table linear",
        "table from a file",
        "table with unit",
        "table with description",
        "stop when",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for kind in [
        "Se", "Sf", "MSe", "MSf", "C", "I", "R", "TF", "GY", "MTF", "MGY",
    ] {
        required.push(format!("{kind} ="));
        if !kind.ends_with("TF") && !kind.ends_with("GY") {
            required.push(format!("{kind} {{}}"));
        }
    }
    let missing: Vec<&String> = required.iter().filter(|r| !forms.contains(*r)).collect();
    assert!(
        missing.is_empty(),
        "forms missing from the corpus: {missing:?}"
    );
    let grammar_tokens = [
        "model", "param", "fn", "let", "bond", "init", "output", "sim", "submodel", "use", "as",
        "if", "else", "der", "->", "|->", "->|", "||", "&&", "==", "!=", "<=", ">=", "<", ">", "+",
        "-", "*", "/", "^", "!", "=", ":", ";", ",", ".", "(", ")", "{", "}", "[", "]", "\"", "e",
        "f", "q", "p", ".5", "5.", "2.5E3", "1e-3", "table", "stop", "when", "csv", "cubic",
        "linear",
    ];
    let missing: Vec<&&str> = grammar_tokens
        .iter()
        .filter(|t| !tokens.contains(**t))
        .collect();
    assert!(
        missing.is_empty(),
        "tokens missing from the corpus: {missing:?}"
    );
}

/// The forms of one statement, as named in `corpus_covers_the_grammar`.
fn item_forms(item: &Item) -> Vec<String> {
    let mut forms = Vec::new();
    let mut with = |base: &str, unit: bool, description: bool| {
        forms.push(base.to_string());
        if unit {
            forms.push(format!("{base} with unit"));
        }
        if description {
            forms.push(format!("{base} with description"));
        }
    };
    match item {
        Item::Model(m) => with("model", false, m.description.is_some()),
        Item::Param(p) => with("param", p.unit.is_some(), p.description.is_some()),
        Item::Let(l) => with("let", l.unit.is_some(), l.description.is_some()),
        Item::Output(o) => with("output", o.unit.is_some(), o.description.is_some()),
        Item::Function(f) => {
            with("fn", false, f.description.is_some());
            if f.params.is_empty() {
                forms.push("fn without arguments".into());
            }
        }
        Item::Junction(j) => {
            let kind = match j.kind {
                bgc::syntax::ast::JunctionKind::Zero => "junction 0",
                bgc::syntax::ast::JunctionKind::One => "junction 1",
            };
            forms.push(kind.into());
            if j.description.is_some() {
                forms.push("junction with description".into());
            }
        }
        Item::Element(e) => {
            let kind = e.kind.keyword();
            match &e.body {
                ElementBody::Value(_) => forms.push(format!("{kind} =")),
                ElementBody::Laws(laws) => {
                    forms.push(format!("{kind} {{}}"));
                    if laws.iter().any(|l| l.derivative) {
                        forms.push("rate law".into());
                    }
                    if laws.iter().any(|l| l.target.port.is_some()) {
                        forms.push("multiport law".into());
                    }
                }
            }
            if !e.ports().is_empty() {
                forms.push("multiport".into());
            }
            if e.description().is_some() {
                forms.push("element with description".into());
            }
        }
        Item::Bond(b) => {
            forms.push("bond".into());
            if !b.id.name.bytes().all(|c| c.is_ascii_digit()) {
                forms.push("bond named".into());
            }
            if b.description().is_some() {
                forms.push("bond with description".into());
            }
            match b.stroke {
                Some(bgc::syntax::ast::StrokeEnd::Tail) => forms.push("bond stroke tail".into()),
                Some(bgc::syntax::ast::StrokeEnd::Head) => forms.push("bond stroke head".into()),
                None => {}
            }
            if b.tail.port().is_some() || b.head.port().is_some() {
                forms.push("bond to a port".into());
            }
        }
        Item::Init(i) => {
            forms.push("init".into());
            if i.target.segments.len() > 2 {
                forms.push("init of a port".into());
            }
        }
        Item::Sim(_) => forms.push("sim".into()),
        Item::Submodel(_) => forms.push("submodel".into()),
        Item::Use(_) => forms.push("use".into()),
        Item::Import(_) => forms.push("import".into()),
        Item::Input(_) => forms.push("input".into()),
        Item::Instance(_) => forms.push("instance".into()),
        Item::For(_) => forms.push("for".into()),
        Item::Table(t) => {
            forms.push("table".into());
            if let Some((method, _)) = t.method {
                forms.push(format!("table {}", method.keyword()));
            }
            if matches!(t.points, bgc::syntax::ast::TablePoints::File(_)) {
                forms.push("table from a file".into());
            }
            if t.unit.is_some() {
                forms.push("table with unit".into());
            }
            if t.description.is_some() {
                forms.push("table with description".into());
            }
        }
        Item::Stop(_) => forms.push("stop when".into()),
    }
    forms
}
