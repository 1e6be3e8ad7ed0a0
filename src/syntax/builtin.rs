//! The built-in functions of the language: their names, arities and values.
//!
//! A name is a language fact (the elaborator keeps a built-in's name
//! unprefixed inside an instance; the resolver turns a call into a
//! [`Builtin`]); every later stage evaluates, differentiates or emits it.

use crate::runtime::kernels::sign;

/// The built-in functions of the language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Builtin {
    /// `sqrt(x)`: NaN below zero.
    Sqrt,
    /// `abs(x)`.
    Abs,
    /// `sign(x)`: -1, 0 or 1 (NaN for NaN).
    Sign,
    /// `min(a, b)`.
    Min,
    /// `max(a, b)`.
    Max,
    /// `exp(x)`.
    Exp,
    /// `ln(x)`: the natural logarithm.
    Ln,
    /// `log10(x)`: the logarithm to base 10.
    Log10,
    /// `sin(x)`, `x` in radians.
    Sin,
    /// `cos(x)`, `x` in radians.
    Cos,
    /// `tan(x)`, `x` in radians.
    Tan,
    /// `atan(x)`, in radians.
    Atan,
    /// `atan2(y, x)`: the angle of the point `(x, y)`, in radians, in `[-pi, pi]`.
    Atan2,
    /// `tanh(x)`.
    Tanh,
    /// `step(t0)`: 0 before `t0`, 1 from `t0` on.
    Step,
    /// `ramp(t0)`: `max(0, t - t0)`; `ramp(t0, d)`: rises from 0 to 1 over `d` from `t0`.
    Ramp,
    /// `ssqrt(x, x_tr)`: the signed square root `x / (x^2 + x_tr^2)^(1/4)`, linear near zero.
    Ssqrt,
    /// `stribeck(v, Fc, Fs, vs, v_eps)`: friction force with a stiction peak,
    /// `(Fc + (Fs - Fc) exp(-(v/vs)^2)) tanh(v/v_eps)`, smooth through `v = 0`.
    Stribeck,
}

impl Builtin {
    /// Every built-in, for documentation and lookup.
    pub const ALL: &'static [Builtin] = &[
        Builtin::Sqrt,
        Builtin::Abs,
        Builtin::Sign,
        Builtin::Min,
        Builtin::Max,
        Builtin::Exp,
        Builtin::Ln,
        Builtin::Log10,
        Builtin::Sin,
        Builtin::Cos,
        Builtin::Tan,
        Builtin::Atan,
        Builtin::Atan2,
        Builtin::Tanh,
        Builtin::Step,
        Builtin::Ramp,
        Builtin::Ssqrt,
        Builtin::Stribeck,
    ];

    /// The name as written in a model.
    pub fn name(self) -> &'static str {
        match self {
            Builtin::Sqrt => "sqrt",
            Builtin::Abs => "abs",
            Builtin::Sign => "sign",
            Builtin::Min => "min",
            Builtin::Max => "max",
            Builtin::Exp => "exp",
            Builtin::Ln => "ln",
            Builtin::Log10 => "log10",
            Builtin::Sin => "sin",
            Builtin::Cos => "cos",
            Builtin::Tan => "tan",
            Builtin::Atan => "atan",
            Builtin::Atan2 => "atan2",
            Builtin::Tanh => "tanh",
            Builtin::Step => "step",
            Builtin::Ramp => "ramp",
            Builtin::Ssqrt => "ssqrt",
            Builtin::Stribeck => "stribeck",
        }
    }

    /// Looks a built-in up by name.
    pub fn from_name(name: &str) -> Option<Builtin> {
        Builtin::ALL.iter().copied().find(|b| b.name() == name)
    }

    /// The accepted numbers of arguments, as an inclusive range.
    pub fn arity(self) -> (usize, usize) {
        match self {
            Builtin::Min | Builtin::Max | Builtin::Atan2 | Builtin::Ssqrt => (2, 2),
            Builtin::Ramp => (1, 2),
            Builtin::Stribeck => (5, 5),
            _ => (1, 1),
        }
    }

    /// Functions of time whose arguments are event times (`step`, `ramp`).
    pub fn is_time_function(self) -> bool {
        matches!(self, Builtin::Step | Builtin::Ramp)
    }

    /// Evaluates the function on numbers (`t` for the time functions).
    pub fn eval(self, args: &[f64], t: f64) -> f64 {
        let a = args.first().copied().unwrap_or(f64::NAN);
        let b = args.get(1).copied().unwrap_or(f64::NAN);
        match self {
            Builtin::Sqrt => a.sqrt(),
            Builtin::Abs => a.abs(),
            Builtin::Sign => sign(a),
            Builtin::Min => a.min(b),
            Builtin::Max => a.max(b),
            Builtin::Exp => a.exp(),
            Builtin::Ln => a.ln(),
            Builtin::Log10 => a.log10(),
            Builtin::Sin => a.sin(),
            Builtin::Cos => a.cos(),
            Builtin::Tan => a.tan(),
            Builtin::Atan => a.atan(),
            Builtin::Atan2 => a.atan2(b),
            Builtin::Tanh => a.tanh(),
            Builtin::Step => {
                if t >= a {
                    1.0
                } else {
                    0.0
                }
            }
            Builtin::Ramp => {
                if args.len() == 2 {
                    ((t - a) / b).clamp(0.0, 1.0)
                } else {
                    (t - a).max(0.0)
                }
            }
            Builtin::Ssqrt => crate::runtime::kernels::ssqrt(a, b),
            Builtin::Stribeck => {
                let arg = |i: usize| args.get(i).copied().unwrap_or(f64::NAN);
                let (fc, fs, vs, eps) = (arg(1), arg(2), arg(3), arg(4));
                (fc + (fs - fc) * (-(a / vs) * (a / vs)).exp()) * (a / eps).tanh()
            }
        }
    }
}
