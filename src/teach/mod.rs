//! Teaching: the causality assignment and the derivation of the state
//! equations, told the way a textbook (or a student with a pencil) would.
//!
//! [`explain::explain`] turns a [`Causality`](crate::causality::Causality)
//! into numbered steps (`bgc explain model.bg`); [`derivation::derivation`]
//! turns the graph, its causality and its
//! [`Equations`](crate::equations::Equations) into the junction equations,
//! the constitutive laws in causal form, the state equations and, for a
//! linear model, the matrices `A`, `B`, `C`, `D` (`bgc equations model.bg`),
//! which [`render`] prints as text or LaTeX, with the poles of `A`
//! ([`poles`]: eigenvalues by nalgebra, told as time constants, natural
//! frequencies and damping ratios). Expressions are printed through
//! the display tree of [`term`].
//!
//! This module reads the other stages' results and builds text; it never
//! prints and never changes what it reads.

pub(crate) mod algebra;
pub mod derivation;
pub mod explain;
pub mod linear;
pub mod lower;
pub mod names;
pub mod poles;
pub mod render;
pub mod term;
pub mod units;
