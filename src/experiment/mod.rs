//! Experiments: a configuration from a protocol, closed-loop runs with noise and trials, their
//! metrics, parallel sweeps and per-step traces.

pub mod config;
pub mod metrics;
pub mod noise;
pub mod protocol;
pub mod runner;
pub mod sweep;
pub mod trace;
