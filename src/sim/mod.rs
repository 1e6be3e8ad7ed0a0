//! Simulation: solvers, trajectories and their writers.

pub mod csv;
pub mod plot;
pub mod solver;
pub mod trajectory;
