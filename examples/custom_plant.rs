//! A plant of your own through the library: a mass on a spring with damping, `x = [p, v]`,
//! pushed by a force `u`, learned by event-driven dHDP under the paper's protocol and compared
//! with time-driven learning over a few seeds.
//!
//! `cargo run --release --example custom_plant`

use edhdp::plants::{Parameter, PlantError};
use edhdp::prelude::*;

/// `p' = p + dt v`, `v' = v + dt (-k p - c v + u) / m`: semi-implicit Euler, equilibrium at 0.
struct Spring {
    x: [f64; 2],
}

const DT: f64 = 0.05;
const STIFFNESS: f64 = 2.0;
const DAMPING: f64 = 0.1;
const MASS: f64 = 1.0;

impl Plant for Spring {
    fn name(&self) -> &'static str {
        "spring"
    }

    fn description(&self) -> &'static str {
        "a damped mass on a spring, pushed by a force"
    }

    fn control_dim(&self) -> usize {
        1
    }

    fn state_names(&self) -> &'static [&'static str] {
        &["p", "v"]
    }

    fn reset(&mut self, x: &[f64]) -> Result<(), PlantError> {
        edhdp::plants::check_state(x, 2)?;
        self.x.copy_from_slice(x);
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn step(&mut self, u: &[f64]) {
        let [p, v] = self.x;
        let v = v + DT * (-STIFFNESS * p - DAMPING * v + u[0]) / MASS;
        self.x = [p + DT * v, v];
    }

    fn default_cost(&self) -> Cost {
        Cost::diagonal(&[1.0, 0.1], &[0.1])
    }

    fn default_x0(&self) -> Vec<f64> {
        vec![1.0, 0.0]
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![
            Parameter {
                name: "dt",
                value: DT,
                unit: "s",
            },
            Parameter {
                name: "stiffness",
                value: STIFFNESS,
                unit: "N/m",
            },
            Parameter {
                name: "damping",
                value: DAMPING,
                unit: "N·s/m",
            },
            Parameter {
                name: "mass",
                value: MASS,
                unit: "kg",
            },
        ]
    }
}

fn main() {
    let mut plant = Spring { x: [1.0, 0.0] };
    println!("trigger        seed  events  updates      cost  |x(K)|");
    for trigger in ["paper:0", "paper:0.01", "periodic:10"] {
        let mut config = Config::with_protocol(&plant, Protocol::Paper);
        config.agent.trigger = trigger.parse::<TriggerSpec>().expect("a valid trigger");
        config.steps = 400;
        config.check(&plant).expect("a valid configuration");
        for seed in 0..3 {
            let o = run(&config, &mut plant, seed, None, &mut Silent).expect("the run starts");
            let m = &o.metrics;
            println!(
                "{trigger:<13} {seed:>5} {:>7} {:>8} {:>9.2} {:>7.4}{}",
                m.events,
                m.updates,
                m.cost,
                m.final_state_norm,
                if m.diverged { "  (diverged)" } else { "" }
            );
        }
    }
}
