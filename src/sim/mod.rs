//! Simulation: runs of the solvers (`crate::runtime::solver`) on a
//! model, trajectories and their writers.

mod cancel;
pub mod csv;
pub mod exact;
mod failure;
pub mod plan;
pub mod plot;
pub mod run;
mod scales;
mod singular;
mod stiff;
pub mod sweep;
pub mod trajectory;
pub mod window;
