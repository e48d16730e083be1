//! Named protocols: documented presets of every default of a run (`--protocol NAME`).
//!
//! A protocol fixes the agent (network sizes, learning rates, cycles, guards), the trials and
//! the default β grid of a plant; command-line flags still override any single value, and a
//! results file records the protocol's name beside every resolved value.

use crate::agent::{AgentConfig, RateSchedule};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A named preset of defaults.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// The seed paper (Zhao, Si & Sun, §IV): fixed input weights, 6 hidden units, weights in
    /// ±0.4, one training cycle, constant rates l_c = l_a = 0.1, α = 1. The linear plant's default.
    Paper,
    /// This suite's setting for the physics plants: Si & Wang 2001's dHDP (learned input
    /// weights, α = 0.95, internal cycles, falling rates, a critic guard) with inputs
    /// normalised per component, chosen so that the cart-pole and the pendulum learn
    /// (docs/algorithm.md). The default of `cartpole*` and `pendulum*`.
    Physics,
}

/// Every protocol, in listing order.
pub const ALL: &[Protocol] = &[Protocol::Paper, Protocol::Physics];

impl Protocol {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Paper => "paper",
            Protocol::Physics => "physics",
        }
    }

    /// One line on where the protocol comes from.
    pub fn summary(self) -> &'static str {
        match self {
            Protocol::Paper => {
                "the seed paper's setting (Zhao, Si & Sun, Sec. IV): fixed input weights, one cycle, constant rates"
            }
            Protocol::Physics => {
                "this suite's physics setting: Si & Wang 2001's dHDP (learned input weights, cycles, falling rates, critic guard), tuned per plant over seeds 0-19 and measured over 100"
            }
        }
    }

    /// The protocol a plant runs by default: the paper's on the linear plant, the physics
    /// setting on the rapier plants and their analytic twins.
    pub fn default_for(plant: &str) -> Self {
        if physics_setting(plant).is_some() {
            Protocol::Physics
        } else {
            Protocol::Paper
        }
    }

    /// The agent of this protocol on `plant`, and the run-level values it sets.
    pub fn preset(self, plant: &str) -> Preset {
        let paper = Preset {
            agent: AgentConfig::default(),
            steps: 1000,
            max_trials: 100,
            failure_cost: 0.0,
            betas: vec![0.0, 1e-4, 1e-3, 1e-2, 0.1],
        };
        match (self, physics_setting(plant)) {
            (Protocol::Paper, _) | (Protocol::Physics, None) => paper,
            (Protocol::Physics, Some(s)) => Preset {
                agent: AgentConfig {
                    critic_hidden: s.hidden.0,
                    actor_hidden: s.hidden.1,
                    input_scale: Some(s.input_scale.to_vec()),
                    learn_input_weights: true,
                    critic_rescale: 1.5,
                    l_c: s.rates.0,
                    l_a: s.rates.1,
                    rate_schedule: RateSchedule {
                        decrement: s.decrement,
                        every: 50,
                        floor: 0.005,
                    },
                    alpha: 0.95,
                    critic_cycles: 50,
                    actor_cycles: 100,
                    critic_tolerance: 0.05,
                    actor_tolerance: 0.005,
                    ..AgentConfig::default()
                },
                steps: 5000,
                max_trials: 1000,
                failure_cost: 1.0,
                betas: s.betas.to_vec(),
            },
        }
    }

    /// Where each value of the protocol comes from, field by field, for `edhdp protocols`.
    pub fn sources(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Protocol::Paper => &[
                ("critic_hidden, actor_hidden", "paper Sec. IV: 6"),
                ("init_range", "paper Sec. IV: uniform in [-0.4, 0.4]"),
                ("l_c, l_a", "paper Sec. IV: 0.1, constant"),
                ("alpha", "paper eq. 12: 1 (no discount)"),
                ("critic_cycles, actor_cycles", "paper: one update per event"),
                ("learn_input_weights", "paper eqs. 10-11: tau fixed"),
                (
                    "steps, max_trials, failure_cost",
                    "this suite: 1000, 100, 0 (the paper has no failure)",
                ),
                ("betas", "this suite: a decade grid"),
            ],
            Protocol::Physics => &[
                (
                    "alpha, cycles, tolerances",
                    "Si & Wang 2001: 0.95, N_c 50, N_a 100, T_c 0.05, T_a 0.005",
                ),
                (
                    "learn_input_weights",
                    "Si & Wang 2001: both layers of both networks learn",
                ),
                (
                    "critic_rescale",
                    "Si & Wang 2001: critic weights rescaled when max |w| > 1.5",
                ),
                (
                    "input_scale",
                    "this suite: typical magnitudes (Si & Wang normalised their inputs)",
                ),
                (
                    "hidden, l_c, l_a, schedule",
                    "this suite: chosen over seeds 0-19 (docs/algorithm.md)",
                ),
                (
                    "failure_cost",
                    "this suite: 1 on the step that ends a trial",
                ),
                (
                    "steps, max_trials",
                    "this suite: trials of 5000 steps (100 s) within 1000",
                ),
                ("betas", "this suite: the plant's useful range of eq. 25"),
            ],
        }
    }
}

/// What a protocol sets for one plant.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// The agent.
    pub agent: AgentConfig,
    /// Steps per run, or per successful trial on a plant that can fail.
    pub steps: usize,
    /// Trial budget.
    pub max_trials: usize,
    /// Extra cost of the step that ends a trial.
    pub failure_cost: f64,
    /// The β values `sweep` runs when `--betas` is not given.
    pub betas: Vec<f64>,
}

/// The per-plant values of the physics protocol.
struct PhysicsSetting {
    /// Typical magnitudes of the state components, then the control.
    input_scale: &'static [f64],
    /// `(N_hc, N_ha)`.
    hidden: (usize, usize),
    /// `(l_c, l_a)` at the start of a trial.
    rates: (f64, f64),
    /// How much both rates fall every 50 steps of a trial (down to 0.005).
    decrement: f64,
    /// The default β grid: the range where eq. 25 saves updates and still learns.
    betas: &'static [f64],
}

fn physics_setting(plant: &str) -> Option<PhysicsSetting> {
    if plant.starts_with("cartpole") {
        Some(PhysicsSetting {
            // x 2.4 m, ẋ 2 m/s, θ 12° = 0.21 rad, θ̇ 2 rad/s; force 10 N.
            input_scale: &[2.4, 2.0, 0.21, 2.0, 10.0],
            hidden: (12, 12),
            rates: (0.08, 0.3),
            decrement: 0.01,
            betas: &[0.0, 1e-3, 3e-3, 1e-2, 3e-2, 0.1],
        })
    } else if plant.starts_with("pendulum") {
        Some(PhysicsSetting {
            // θ 0.5 rad, θ̇ 2 rad/s; torque 3 N·m.
            input_scale: &[0.5, 2.0, 3.0],
            hidden: (6, 6),
            // 0.15 keeps eq. 26 true at every update (l < 1/N_h).
            rates: (0.15, 0.15),
            decrement: 0.05,
            betas: &[0.0, 1e-3, 3e-3, 1e-2, 3e-2, 0.1],
        })
    } else {
        None
    }
}

impl fmt::Display for Protocol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Protocol {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        ALL.iter().copied().find(|p| p.name() == s).ok_or_else(|| {
            let names: Vec<&str> = ALL.iter().map(|p| p.name()).collect();
            format!("unknown protocol '{s}' (known: {})", names.join(", "))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_protocol_round_trips_its_name() {
        for p in ALL {
            assert_eq!(p.name().parse::<Protocol>(), Ok(*p));
        }
        assert!("si-wang-typo".parse::<Protocol>().is_err());
    }

    #[test]
    fn presets_pass_the_agent_checks_on_every_plant() {
        for p in ALL {
            for plant in edhdp_plants::NAMES {
                let preset = p.preset(plant);
                preset.agent.check().unwrap();
                assert_eq!(
                    preset.betas[0], 0.0,
                    "{p} on {plant}: the grid starts time-driven"
                );
            }
        }
    }

    #[test]
    fn the_paper_is_the_linear_plant_default() {
        assert_eq!(Protocol::default_for("linear"), Protocol::Paper);
        assert_eq!(Protocol::default_for("cartpole-rk4"), Protocol::Physics);
        assert_eq!(
            Protocol::preset(Protocol::Paper, "cartpole").agent,
            AgentConfig::default()
        );
    }
}
