//! Experiments: a configuration from a protocol, closed-loop runs with noise and trials, their
//! metrics, parallel sweeps and per-step traces.

pub mod clock;
pub mod config;
pub mod jobs;
pub mod metrics;
pub mod noise;
pub mod protocol;
pub mod record;
pub mod runner;
pub mod settings;
pub mod trace;
