//! Closed-loop runs of the library's runner.

mod allocation;
mod runner;
