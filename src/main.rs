//! The `edhdp` command-line program.

fn main() {}
