//! The agent against its equations (`docs/algorithm.md`).

mod conformance;
mod gradients;
mod triggers;
