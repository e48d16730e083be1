//! The algorithm of `docs/algorithm.md`: the networks, the trigger rules and the agent that
//! steps them (no I/O, no allocation in a step).

pub mod agent;
pub mod math;
pub mod networks;
pub mod sigmoid;
pub mod trigger;
