//! Plants that event-driven dHDP learns to control, behind one [`Plant`] trait.
//!
//! A plant is a discrete-time system `x(k+1) = f(x(k), u(k))` with its equilibrium at the
//! origin (`f(0, 0) = 0`, paper Assumption 1). It owns its state, so that a physics plant can
//! keep its simulation world between steps; [`Plant::reset`] puts it in an exact state.
//! The linear plant and the analytic twins never allocate in a step; the rapier plants do
//! (rapier's solver manages its own buffers).

#![warn(missing_docs)]

mod cartpole;
mod integrator;
mod linear;
mod multibody;
mod pendulum;

pub use cartpole::{CartPole, CartPoleModel, CartPoleParams};
pub use integrator::Integrator;
pub use linear::Linear;
pub use pendulum::{Pendulum, PendulumModel, PendulumParams};

use std::fmt;

/// The quadratic cost `r = xᵀ Q x + uᵀ R u` of paper eq. 7, with both matrices row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Cost {
    /// `Q`, `m × m`, row-major.
    pub q: Vec<f64>,
    /// `R`, `n × n`, row-major.
    pub r: Vec<f64>,
}

impl Cost {
    /// A diagonal cost: `Q = diag(q)`, `R = diag(r)`.
    pub fn diagonal(q: &[f64], r: &[f64]) -> Self {
        fn diag(d: &[f64]) -> Vec<f64> {
            let n = d.len();
            let mut m = vec![0.0; n * n];
            for (i, v) in d.iter().enumerate() {
                m[i * n + i] = *v;
            }
            m
        }
        Self {
            q: diag(q),
            r: diag(r),
        }
    }
}

/// Why a plant refused a state or a control.
#[derive(Clone, Debug, PartialEq)]
pub enum PlantError {
    /// A state of the wrong length.
    StateDim {
        /// The plant's state dimension.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A state with a NaN or an infinity.
    NonFinite,
}

impl fmt::Display for PlantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlantError::StateDim { expected, got } => {
                write!(f, "state has {got} components, the plant has {expected}")
            }
            PlantError::NonFinite => write!(f, "state is not finite"),
        }
    }
}

impl std::error::Error for PlantError {}

/// One physical parameter of a plant, for listings and results files.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    /// Name, e.g. `"pole_mass"`.
    pub name: &'static str,
    /// Value in SI units.
    pub value: f64,
    /// Unit, e.g. `"kg"`; empty for dimensionless.
    pub unit: &'static str,
}

/// A discrete-time plant `x(k+1) = f(x(k), u(k))` (paper eq. 1).
pub trait Plant: Send {
    /// Short name used on the command line and in results files (`"linear"`).
    fn name(&self) -> &'static str;

    /// One-line description for listings.
    fn description(&self) -> &'static str;

    /// Dimension `m` of the state.
    fn state_dim(&self) -> usize {
        self.state_names().len()
    }

    /// Dimension `n` of the control.
    fn control_dim(&self) -> usize;

    /// Names of the state components, in order (CSV headers, docs).
    fn state_names(&self) -> &'static [&'static str];

    /// Puts the plant in exactly the state `x`.
    fn reset(&mut self, x: &[f64]) -> Result<(), PlantError>;

    /// The current state `x(k)`.
    fn state(&self) -> &[f64];

    /// Advances one step under the control `u` (length [`Plant::control_dim`]).
    ///
    /// It runs inside the learning loop: a plant should not allocate here (the linear plant
    /// and the analytic twins do not, `tests/alloc.rs`; rapier's step does).
    fn step(&mut self, u: &[f64]);

    /// The control the actuator applies for the command `u`, after saturation, into `out`
    /// (for listings such as `edhdp simulate`; [`Plant::step`] applies it itself). The command
    /// itself for a plant without an actuator limit.
    fn applied(&self, u: &[f64], out: &mut [f64]) {
        out.copy_from_slice(u);
    }

    /// Whether the current state is a failure that ends a trial (the cart-pole falls).
    /// Plants without failure never fail.
    fn failed(&self) -> bool {
        false
    }

    /// Half-widths of the actuator's range, per control component: the control the plant
    /// applies ([`Plant::applied`]) never exceeds them in magnitude. Infinite for a plant
    /// without an actuator limit (the default).
    fn control_bounds(&self) -> Vec<f64> {
        vec![f64::INFINITY; self.control_dim()]
    }

    /// Half-widths of the box of states that are not a failure, per state component:
    /// [`Plant::failed`] is true once a component leaves it. Infinite for a component that
    /// never fails, and for every component of a plant without failure (the default).
    fn failure_bounds(&self) -> Vec<f64> {
        vec![f64::INFINITY; self.state_dim()]
    }

    /// The plant's default cost `Q`, `R`.
    fn default_cost(&self) -> Cost;

    /// The plant's default initial state `x(0)`.
    fn default_x0(&self) -> Vec<f64>;

    /// Half-widths of the box around the equilibrium from which a new trial starts after a
    /// failure (uniformly, per component). Zero for plants that never fail.
    fn initial_spread(&self) -> Vec<f64> {
        vec![0.0; self.state_dim()]
    }

    /// The plant's physical parameters, for listings and results files.
    fn parameters(&self) -> Vec<Parameter>;
}

/// Names of every plant [`by_name`] knows, in listing order.
pub const NAMES: &[&str] = &[
    "linear",
    "cartpole",
    "pendulum",
    "cartpole-analytic",
    "cartpole-rk4",
    "pendulum-analytic",
    "pendulum-rk4",
];

/// A fresh plant by its command-line name, or `None` for an unknown name.
pub fn by_name(name: &str) -> Option<Box<dyn Plant>> {
    use Integrator::{Rk4, SemiImplicitEuler};
    let cp = CartPoleParams::default;
    let pd = PendulumParams::default;
    Some(match name {
        "linear" => Box::new(Linear::paper()),
        "cartpole" => Box::new(CartPole::new(cp())),
        "pendulum" => Box::new(Pendulum::new(pd())),
        "cartpole-analytic" => Box::new(CartPoleModel::new(cp(), SemiImplicitEuler)),
        "cartpole-rk4" => Box::new(CartPoleModel::new(cp(), Rk4)),
        "pendulum-analytic" => Box::new(PendulumModel::new(pd(), SemiImplicitEuler)),
        "pendulum-rk4" => Box::new(PendulumModel::new(pd(), Rk4)),
        _ => return None,
    })
}

/// A fresh plant by its command-line name with some of its physical parameters (named as in
/// [`Plant::parameters`]) set to other values; the others keep their defaults. An error names
/// an unknown plant, an unknown parameter, or a value out of its range (masses, lengths, the
/// time step and the limits must be positive, frictions at least 0, every value finite).
/// Only the cart-pole and pendulum families take parameters.
pub fn with_parameters(name: &str, overrides: &[(&str, f64)]) -> Result<Box<dyn Plant>, String> {
    use Integrator::{Rk4, SemiImplicitEuler};
    let plant = by_name(name)
        .ok_or_else(|| format!("unknown plant '{name}' (known: {})", NAMES.join(", ")))?;
    if overrides.is_empty() {
        return Ok(plant);
    }
    let known: Vec<&str> = plant.parameters().iter().map(|p| p.name).collect();
    for (key, value) in overrides {
        if !known.contains(key) {
            return Err(format!(
                "plant {name} has no parameter '{key}' (it has: {})",
                known.join(", ")
            ));
        }
        if !value.is_finite() {
            return Err(format!("{key} = {value} is not a finite number"));
        }
    }
    let family = name.split('-').next().unwrap_or(name);
    Ok(match family {
        "cartpole" => {
            let mut p = CartPoleParams::default();
            for (key, value) in overrides {
                p.set(key, *value)?;
            }
            match name {
                "cartpole" => Box::new(CartPole::new(p)),
                "cartpole-analytic" => Box::new(CartPoleModel::new(p, SemiImplicitEuler)),
                _ => Box::new(CartPoleModel::new(p, Rk4)),
            }
        }
        "pendulum" => {
            let mut p = PendulumParams::default();
            for (key, value) in overrides {
                p.set(key, *value)?;
            }
            match name {
                "pendulum" => Box::new(Pendulum::new(p)),
                "pendulum-analytic" => Box::new(PendulumModel::new(p, SemiImplicitEuler)),
                _ => Box::new(PendulumModel::new(p, Rk4)),
            }
        }
        _ => return Err(format!("plant {name} takes no parameters")),
    })
}

/// Checks `value` for the parameter `key`: `positive` ones must be > 0, the others >= 0.
fn check_parameter(key: &str, value: f64, positive: bool) -> Result<f64, String> {
    if positive && value <= 0.0 {
        return Err(format!("{key} = {value} must be positive"));
    }
    if !positive && value < 0.0 {
        return Err(format!("{key} = {value} must be at least 0"));
    }
    Ok(value)
}

/// Checks that `x` fits a plant of state dimension `m` and is finite.
pub fn check_state(x: &[f64], m: usize) -> Result<(), PlantError> {
    if x.len() != m {
        return Err(PlantError::StateDim {
            expected: m,
            got: x.len(),
        });
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(PlantError::NonFinite);
    }
    Ok(())
}
