//! A mechanical plant written once: its physical description ([`Mechanics`]) and the two kinds
//! of plant built on it, the rapier simulation ([`Simulated`]) and its analytic twins ([`Model`]).

use crate::integrator::{self, Integrator};
use crate::multibody::Articulation;
use crate::{check_state, Cost, Parameter, Plant, PlantError};

/// Longest state a mechanical plant may have (`2 N`).
const MAX_STATE: usize = 8;

/// The physical description of a mechanical plant with `N` generalized coordinates and one
/// actuated control: its parameters, equations of motion, rapier world, failure and protocol
/// data. The state is `[q₀, q̇₀, q₁, q̇₁, …]`.
pub trait Mechanics<const N: usize>: Copy + Send + 'static {
    /// Names of the rapier plant, its semi-implicit Euler twin and its RK4 twin.
    const NAMES: [&'static str; 3];
    /// One-line descriptions, in the same order.
    const DESCRIPTIONS: [&'static str; 3];
    /// Names of the state components.
    const STATE_NAMES: &'static [&'static str];
    /// The sign of each coordinate in rapier's frame (rapier's angles are counter-clockwise).
    const RAPIER_SIGNS: [f64; N];

    /// The default cost `Q`, `R`.
    fn default_cost() -> Cost;
    /// The default initial state.
    fn default_x0() -> Vec<f64>;
    /// Half-widths of the uniform draw of a trial's start after a failure.
    const SPREAD: &'static [f64];
    /// The actuator's output (force or torque) for the command `u`.
    fn actuator(&self, u: f64) -> f64;
    /// The largest magnitude of the actuator's output (`+∞` without a limit).
    fn control_bound(&self) -> f64;
    /// Half-widths of the box of states that are not a failure (`+∞` where none).
    fn failure_bounds(&self) -> Vec<f64>;
    /// Whether `x` is a failure.
    fn failed(&self, x: &[f64]) -> bool;
    /// The physical parameters.
    fn parameters(&self) -> Vec<Parameter>;
    /// Sets the parameter `name` to `value`, checked.
    fn set(&mut self, name: &str, value: f64) -> Result<(), PlantError>;
    /// The time step, s.
    fn dt(&self) -> f64;
    /// The accelerations `q̈` at `(q, q̇)` under the actuator's output `f` (the textbook
    /// equations the analytic twins integrate).
    fn accelerations(&self, q: &[f64; N], v: &[f64; N], f: f64) -> [f64; N];
    /// The rapier world of these parameters (bodies, joints, gravity, time step).
    fn articulation(&self) -> Articulation;
    /// Applies the forces and torques of one rapier step at state `x` under the actuator's
    /// output `f` (friction included) to `sim`, whose forces are cleared.
    fn load(&self, x: &[f64], f: f64, sim: &mut Articulation);
}

/// The `Plant` methods a rapier simulation and its twins share, read off their `params: M`
/// and state `x` (the first `2 N` entries).
macro_rules! shared_plant_methods {
    () => {
        fn applied(&self, u: &[f64], out: &mut [f64]) {
            out[0] = self.params.actuator(u[0]);
        }

        fn control_dim(&self) -> usize {
            1
        }

        fn state_names(&self) -> &'static [&'static str] {
            M::STATE_NAMES
        }

        fn state(&self) -> &[f64] {
            &self.x[..2 * N]
        }

        fn failed(&self) -> bool {
            self.params.failed(&self.x[..2 * N])
        }

        fn control_bounds(&self) -> Vec<f64> {
            vec![self.params.control_bound()]
        }

        fn failure_bounds(&self) -> Vec<f64> {
            self.params.failure_bounds()
        }

        fn default_cost(&self) -> Cost {
            M::default_cost()
        }

        fn default_x0(&self) -> Vec<f64> {
            M::default_x0()
        }

        fn initial_spread(&self) -> Vec<f64> {
            M::SPREAD.to_vec()
        }

        fn sample_initial_state(&self, rng: &mut dyn rand::Rng, out: &mut [f64]) {
            crate::uniform_start(M::SPREAD, rng, out);
        }

        fn parameters(&self) -> Vec<Parameter> {
            self.params.parameters()
        }

        fn dt(&self) -> Option<f64> {
            Some(self.params.dt())
        }
    };
}

/// A mechanical plant simulated by rapier2d in reduced coordinates, with exact resets.
pub struct Simulated<M, const N: usize> {
    params: M,
    sim: Articulation,
    x: [f64; MAX_STATE],
}

impl<M: Mechanics<N>, const N: usize> Simulated<M, N> {
    /// The plant with parameters `params`, at rest at the origin.
    pub fn new(params: M) -> Self {
        let mut plant = Self {
            params,
            sim: params.articulation(),
            x: [0.0; MAX_STATE],
        };
        plant.put(&[0.0; MAX_STATE][..2 * N]);
        plant
    }

    /// The parameters.
    pub fn params(&self) -> &M {
        &self.params
    }

    fn put(&mut self, x: &[f64]) {
        let (mut q, mut v) = ([0.0; N], [0.0; N]);
        for i in 0..N {
            q[i] = M::RAPIER_SIGNS[i] * x[2 * i];
            v[i] = M::RAPIER_SIGNS[i] * x[2 * i + 1];
        }
        self.sim.set_state(&q, &v);
        self.x[..2 * N].copy_from_slice(x);
    }
}

impl<M: Mechanics<N>, const N: usize> Plant for Simulated<M, N> {
    shared_plant_methods!();

    fn name(&self) -> &'static str {
        M::NAMES[0]
    }

    fn description(&self) -> &'static str {
        M::DESCRIPTIONS[0]
    }

    fn reset(&mut self, x: &[f64]) -> Result<(), PlantError> {
        check_state(x, 2 * N)?;
        self.put(x);
        Ok(())
    }

    fn step(&mut self, u: &[f64]) {
        let f = self.params.actuator(u[0]);
        self.sim.clear_forces();
        self.params.load(&self.x[..2 * N], f, &mut self.sim);
        self.sim.step();
        let (mut q, mut v) = ([0.0; N], [0.0; N]);
        self.sim.coordinates(&mut q);
        self.sim.velocities(&mut v);
        for i in 0..N {
            self.x[2 * i] = M::RAPIER_SIGNS[i] * q[i];
            self.x[2 * i + 1] = M::RAPIER_SIGNS[i] * v[i];
        }
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), PlantError> {
        let mut params = self.params;
        params.set(name, value)?;
        *self = Self::new(params);
        Ok(())
    }
}

/// A mechanical plant's textbook equations ([`Mechanics::accelerations`]) integrated directly:
/// the analytic twin of its rapier simulation.
#[derive(Clone, Debug)]
pub struct Model<M, const N: usize> {
    params: M,
    integrator: Integrator,
    x: [f64; MAX_STATE],
}

impl<M: Mechanics<N>, const N: usize> Model<M, N> {
    /// The twin with `params`, stepped by `integrator`, at rest at the origin.
    pub fn new(params: M, integrator: Integrator) -> Self {
        Self {
            params,
            integrator,
            x: [0.0; MAX_STATE],
        }
    }

    /// The parameters.
    pub fn params(&self) -> &M {
        &self.params
    }

    fn variant(&self) -> usize {
        match self.integrator {
            Integrator::SemiImplicitEuler => 1,
            Integrator::Rk4 => 2,
        }
    }
}

impl<M: Mechanics<N>, const N: usize> Plant for Model<M, N> {
    shared_plant_methods!();

    fn name(&self) -> &'static str {
        M::NAMES[self.variant()]
    }

    fn description(&self) -> &'static str {
        M::DESCRIPTIONS[self.variant()]
    }

    fn reset(&mut self, x: &[f64]) -> Result<(), PlantError> {
        check_state(x, 2 * N)?;
        self.x[..2 * N].copy_from_slice(x);
        Ok(())
    }

    fn step(&mut self, u: &[f64]) {
        let p = self.params;
        let f = p.actuator(u[0]);
        let (mut q, mut v) = ([0.0; N], [0.0; N]);
        for i in 0..N {
            q[i] = self.x[2 * i];
            v[i] = self.x[2 * i + 1];
        }
        // Semi-implicit Euler evaluates velocity-dependent terms (friction's sign) at q̇(k), as
        // rapier does.
        integrator::step(self.integrator, p.dt(), &mut q, &mut v, |q, v| {
            p.accelerations(q, v, f)
        });
        for i in 0..N {
            self.x[2 * i] = q[i];
            self.x[2 * i + 1] = v[i];
        }
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), PlantError> {
        self.params.set(name, value)?;
        self.x = [0.0; MAX_STATE];
        Ok(())
    }
}
