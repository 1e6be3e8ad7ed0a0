//! The ground floor: bgc's numerical runtime, shared verbatim by the
//! interpreter and emitted code.
//!
//! Every file of this tree uses only `std` and `self::`/`super::` paths (no
//! `crate::`, no external crate, no `unsafe`, no test module; the test
//! `runtime_is_std_only` in `tests/architecture.rs` scans them), so that
//! `codegen::runtime` can paste the whole tree into emitted Rust with
//! `include_str!` and emitted code computes bit for bit what `bgc sim`
//! computes.
//!
//! - [`settings`]: the settings of a run, `bgc sim`'s defaults and the
//!   output grid;
//! - [`csv`]: the text of a CSV row (bgc's number format);
//! - [`kernels`]: the language's `^` and `sign`, guarded functions, truth
//!   values, table interpolation;
//! - [`lu`]: the dense and banded LU with partial pivoting (real or
//!   complex), the one LU of loops and of the implicit solvers;
//! - [`model`]: what a compiled model does besides its tapes (its time
//!   events in order, its Jacobian entries scattered into dense or band
//!   storage);
//! - [`newton`]: the damped Newton iteration of algebraic loops, the loop
//!   body a closure;
//! - [`solver`]: the ODE solvers (DOPRI5, Radau IIA 5, Rodas4), their
//!   linear algebra, the tolerance rule and the driver with events and
//!   recovery;
//! - [`run`]: the run over the output grid (tolerances, solver options,
//!   start, the loop that evaluates and hands on every row).

pub mod csv;
pub mod kernels;
pub mod lu;
pub mod model;
pub mod newton;
pub mod run;
pub mod settings;
pub mod solver;
