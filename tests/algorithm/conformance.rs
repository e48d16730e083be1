//! The conformance traces of the algorithm (`docs/algorithm.md`): `tests/data/linear_paper_trace.json`
//! (the paper's fixed input weights) and `tests/data/linear_learned_input_trace.json` (learned
//! input weights, §8.1), copied from the project's shared vectors, reproduced step by step on the
//! paper's linear plant.

use edhdp::algorithm::agent::{Agent, AgentConfig};
use edhdp::algorithm::networks::Weights;
use edhdp::plants::{Linear, Plant};
use serde::Deserialize;

#[derive(Deserialize)]
struct Row {
    k: usize,
    x: Vec<f64>,
    event: bool,
    threshold: f64,
    u: Vec<f64>,
    #[serde(rename = "V")]
    v: f64,
    r: f64,
    critic_output_after: Vec<f64>,
    actor_output_after: Vec<Vec<f64>>,
    #[serde(default)]
    critic_input_after: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    actor_input_after: Option<Vec<Vec<f64>>>,
}

#[derive(Deserialize)]
struct Trace {
    initial_weights: Weights,
    traces: std::collections::BTreeMap<String, Vec<Row>>,
}

fn trace() -> Trace {
    let text = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/linear_paper_trace.json"
    ));
    serde_json::from_str(text).expect("trace parses")
}

fn learned_trace() -> Trace {
    let text = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/linear_learned_input_trace.json"
    ));
    serde_json::from_str(text).expect("trace parses")
}

fn close(a: f64, b: f64, what: &str, k: usize) {
    let tol = 1e-12 * (1.0 + b.abs());
    assert!(
        (a - b).abs() <= tol,
        "{what} at k = {k}: got {a:e}, trace has {b:e} (diff {:e})",
        (a - b).abs()
    );
}

fn replay(beta: f64, rows: &[Row], weights: &Weights) {
    replay_with(beta, false, rows, weights)
}

fn replay_with(beta: f64, learn_input_weights: bool, rows: &[Row], weights: &Weights) {
    let config = AgentConfig {
        trigger: edhdp::algorithm::trigger::TriggerSpec::paper(beta),
        learn_input_weights,
        ..AgentConfig::default()
    };
    let mut plant = Linear::paper();
    plant.reset(&plant.default_x0()).unwrap();
    let mut agent = Agent::new(&config, &plant.default_cost(), weights, 2, 1).unwrap();
    for row in rows {
        let x = plant.state().to_vec();
        assert_eq!(row.x.len(), 2);
        for (a, b) in x.iter().zip(&row.x) {
            close(*a, *b, "x", row.k);
        }
        // V(k) with the weights held before this step's update: on non-events the weights
        // have not changed, so the critic as it is before the step gives it.
        let v_before = agent.critic_value(&x, agent.control());
        let info = agent.step(&x);
        assert_eq!(info.event, row.event, "event at k = {}", row.k);
        close(info.threshold, row.threshold, "threshold", row.k);
        let u = agent.control().to_vec();
        close(u[0], row.u[0], "u", row.k);
        let v = info.value.unwrap_or(v_before);
        close(v, row.v, "V", row.k);
        close(agent.cost(&x, &u), row.r, "r", row.k);
        let w = agent.weights();
        for (a, b) in w.critic_output.iter().zip(&row.critic_output_after) {
            close(*a, *b, "critic_output_after", row.k);
        }
        for (a, b) in w.actor_output.iter().zip(&row.actor_output_after) {
            close(a[0], b[0], "actor_output_after", row.k);
        }
        for (got, want, what) in [
            (
                &w.critic_input,
                &row.critic_input_after,
                "critic_input_after",
            ),
            (&w.actor_input, &row.actor_input_after, "actor_input_after"),
        ] {
            match want {
                Some(want) => {
                    assert_eq!(got.len(), want.len());
                    for (a, b) in got.iter().flatten().zip(want.iter().flatten()) {
                        close(*a, *b, what, row.k);
                    }
                }
                // The paper's trace: the input weights never move.
                None if !learn_input_weights => {
                    let initial = if what == "critic_input_after" {
                        &weights.critic_input
                    } else {
                        &weights.actor_input
                    };
                    assert_eq!(got, initial, "{what} at k = {}", row.k);
                }
                None => panic!("trace row {} lacks {what}", row.k),
            }
        }
        plant.step(&u);
    }
}

#[test]
fn time_driven_trace_is_reproduced() {
    // β = 0: every one of the 12 steps is an event, 11 updates.
    let t = trace();
    let rows = &t.traces["beta=0"];
    assert_eq!(rows.len(), 12);
    assert!(rows.iter().all(|r| r.event));
    replay(0.0, rows, &t.initial_weights);
}

#[test]
fn event_driven_trace_is_reproduced() {
    // β = 0.001 over 60 steps: events are sparse, the control is held between them.
    let t = trace();
    let rows = &t.traces["beta=0.001"];
    assert_eq!(rows.len(), 60);
    assert!(rows.iter().any(|r| !r.event));
    replay(0.001, rows, &t.initial_weights);
}

#[test]
fn learned_input_weights_time_driven_trace_is_reproduced() {
    // §8.1, β = 0: τ_c and τ_a learn by the same gradients as ω_c and ω_a, all taken with the
    // weights held before the step's update; 12 events, 11 updates.
    let t = learned_trace();
    let rows = &t.traces["beta=0"];
    assert_eq!(rows.len(), 12);
    replay_with(0.0, true, rows, &t.initial_weights);
}

#[test]
fn learned_input_weights_event_driven_trace_is_reproduced() {
    // §8.1, β = 0.001: eq. 25's L_a = ½σ_max(τ_a) follows τ_a as it is at the start of each
    // step, so the threshold moves with the learned input weights.
    let t = learned_trace();
    let rows = &t.traces["beta=0.001"];
    assert_eq!(rows.len(), 60);
    assert!(rows.iter().any(|r| !r.event));
    replay_with(0.001, true, rows, &t.initial_weights);
}
