//! `edhdp plants`: every plant with its state, control and physical parameters.

use edhdp::error::Error;
use std::fmt::Write as _;

pub fn run() -> Result<(), Error> {
    let mut s = String::new();
    for name in edhdp_plants::NAMES {
        let p = super::plant(name)?;
        let _ = writeln!(s, "{name}: {}", p.description());
        let _ = writeln!(
            s,
            "  state [{}], control dimension {}, default x0 {:?}",
            p.state_names().join(", "),
            p.control_dim(),
            p.default_x0()
        );
        for param in p.parameters() {
            let unit = if param.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", param.unit)
            };
            let _ = writeln!(s, "  {:<20} {}{unit}", param.name, param.value);
        }
    }
    super::emit(&s)?;
    Ok(())
}
