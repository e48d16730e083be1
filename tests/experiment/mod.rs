//! Closed-loop runs of the library's runner.

mod allocation;
mod budget;
mod counts;
mod runner;
