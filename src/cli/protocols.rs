//! `edhdp protocols`: every protocol with every value it resolves to on every plant, and
//! where each value comes from.

use edhdp::error::Error;
use edhdp::experiment::config::Config;
use edhdp::experiment::protocol::{Preset, Protocol, ALL};
use std::fmt::Write as _;

pub fn run() -> Result<(), Error> {
    let mut s = String::new();
    for &protocol in ALL {
        let _ = writeln!(s, "{protocol}: {}", protocol.summary());
        let _ = writeln!(s, "  sources:");
        for (field, source) in protocol.sources() {
            let _ = writeln!(s, "    {field:<40} {source}");
        }
        // The primary plants (the analytic twins share their rapier plant's values).
        for name in edhdp_plants::primary()
            .map(|r| r.name)
            .filter(|n| protocol.supports(n))
        {
            let plant = super::plant(name)?;
            let c = Config::with_protocol(plant.as_ref(), protocol);
            let default = if Protocol::default_for(name) == protocol {
                " (default)"
            } else {
                ""
            };
            let _ = writeln!(s, "  {name}{default}:");
            for (key, value) in values(&c, &protocol.preset(name)) {
                let _ = writeln!(s, "    {key:<40} {value}");
            }
        }
    }
    s.push_str(
        "Flags override single values; a results file records the protocol and every value.\n",
    );
    super::emit(&s)?;
    Ok(())
}

/// Every value of a resolved configuration, as `edhdp protocols` prints it.
fn values(c: &Config, preset: &Preset) -> Vec<(&'static str, String)> {
    let a = &c.agent;
    let list = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
    let rules = preset
        .other_rules
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(" ");
    vec![
        ("betas (sweep grid)", list(&preset.betas)),
        (
            "other rules (sweep grid)",
            if rules.is_empty() {
                "none".into()
            } else {
                rules
            },
        ),
        (
            "critic_hidden, actor_hidden",
            format!("{}, {}", a.critic_hidden, a.actor_hidden),
        ),
        ("critic_bias", a.critic_bias.to_string()),
        ("init_range", a.init_range.to_string()),
        (
            "input_scale",
            a.input_scale.as_deref().map_or("none".into(), list),
        ),
        ("learn_input_weights", a.learn_input_weights.to_string()),
        ("critic_rescale", a.critic_rescale.to_string()),
        ("bipolar_output", a.bipolar_output.to_string()),
        ("critic_first", a.critic_first.to_string()),
        (
            "bang_bang",
            if a.bang_bang > 0.0 {
                format!("+-{}", a.bang_bang)
            } else {
                "off".into()
            },
        ),
        (
            "dead_band",
            if a.dead_band > 0.0 {
                a.dead_band.to_string()
            } else {
                "none".into()
            },
        ),
        ("l_c, l_a", format!("{}, {}", a.l_c, a.l_a)),
        (
            "rate decrement / every / floor",
            format!(
                "{} / {} / {}",
                a.rate_schedule.decrement, a.rate_schedule.every, a.rate_schedule.floor
            ),
        ),
        ("alpha", a.alpha.to_string()),
        (
            "critic_cycles, actor_cycles",
            format!("{}, {}", a.critic_cycles, a.actor_cycles),
        ),
        (
            "critic_tolerance, actor_tolerance",
            format!("{}, {}", a.critic_tolerance, a.actor_tolerance),
        ),
        ("steps", c.steps.to_string()),
        ("max_trials", c.max_trials.to_string()),
        ("failure_cost", c.failure_cost.to_string()),
        ("q (rows)", format!("{:?}", c.q)),
        ("r (rows)", format!("{:?}", c.r)),
        ("x0", list(&c.x0)),
        (
            "trial_spread",
            c.trial_spread.as_deref().map_or("the plant's".into(), list),
        ),
        (
            "redraw (failures, within)",
            c.redraw.map_or("off".into(), |r| {
                format!("{}, {} steps", r.failures, r.within)
            }),
        ),
        (
            "plant_parameters",
            if c.plant_parameters.is_empty() {
                "the plant's".into()
            } else {
                c.plant_parameters
                    .iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(",")
            },
        ),
        ("seeds", c.seeds.to_string()),
        ("divergence_limit", c.divergence_limit.to_string()),
    ]
}
