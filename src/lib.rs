//! Event-driven direct heuristic dynamic programming (dHDP) after Zhao, Si and Sun, with the
//! harness that measures it on the paper's linear plant and on rapier physics plants.
//!
//! Data flows plant → [`runner`] (noise, divergence checks, trials) → [`agent`] (trigger,
//! networks, updates) → [`metrics`] → [`results`]. The algorithm modules do no I/O.

pub mod agent;
pub mod cli;
pub mod compare;
pub mod config;
pub mod error;
pub mod export;
pub mod figures;
pub mod math;
pub mod merge;
pub mod meta;
pub mod metrics;
pub mod networks;
pub mod noise;
pub mod output;
pub mod plot;
pub mod protocol;
pub mod results;
pub mod runner;
pub mod stats;
pub mod sweep;
pub mod trace;
pub mod trigger;

pub use edhdp_plants as plants;
