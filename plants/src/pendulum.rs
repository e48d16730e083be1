//! A torque-limited inverted pendulum: one uniform rod on a revolute joint, simulated by
//! rapier2d, and its textbook equation as analytic counterparts.

use crate::integrator::{self, Integrator};
use crate::multibody::Articulation;
use crate::{check_state, Cost, Parameter, Plant, PlantError};
use rapier2d::prelude::*;

/// Physical parameters of the pendulum. [`Default`] is a 1 kg, 1 m rod whose actuator cannot
/// hold it statically beyond `asin(τ_max / (m g l)) ≈ 38°`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PendulumParams {
    /// Gravitational acceleration `g`, m/s². Default 9.8.
    pub gravity: f64,
    /// Rod mass `m`, kg. Default 1.0.
    pub mass: f64,
    /// Half the rod's length `l`, m: the distance from the pivot to the centre of mass. The
    /// rod is uniform, inertia `m l²/3` about its centre, `4 m l²/3` about the pivot. Default 0.5.
    pub half_length: f64,
    /// Viscous friction of the pivot, `b`: a torque `-b θ̇`, N·m·s/rad. Default 0.01.
    pub friction: f64,
    /// Time step, s. Default 0.02.
    pub dt: f64,
    /// The actuator saturates at `±torque_limit`, N·m: `τ = τ_max tanh(u / τ_max)`. Default 3.
    pub torque_limit: f64,
    /// A trial fails when `|θ|` exceeds this, rad (the rod has fallen). Default π/2.
    pub angle_limit: f64,
}

impl Default for PendulumParams {
    fn default() -> Self {
        Self {
            gravity: 9.8,
            mass: 1.0,
            half_length: 0.5,
            friction: 0.01,
            dt: 0.02,
            torque_limit: 3.0,
            angle_limit: std::f64::consts::FRAC_PI_2,
        }
    }
}

impl PendulumParams {
    /// The torque at the pivot for a control `u`: `τ_max tanh(u / τ_max)`.
    #[inline]
    pub fn torque(&self, u: f64) -> f64 {
        self.torque_limit * (u / self.torque_limit).tanh()
    }

    /// The angular acceleration `θ̈ = (m g l sinθ - b θ̇ + τ) / (4 m l²/3)`, θ = 0 upright and
    /// counter-clockwise positive.
    #[inline]
    pub fn acceleration(&self, theta: f64, theta_dot: f64, torque: f64) -> f64 {
        let l = self.half_length;
        (self.mass * self.gravity * l * theta.sin() - self.friction * theta_dot + torque)
            / (4.0 / 3.0 * self.mass * l * l)
    }

    /// Sets the parameter `key` (a name of [`PendulumParams::parameters`]) to `value`, checked.
    pub(crate) fn set(&mut self, key: &str, value: f64) -> Result<(), String> {
        use crate::check_parameter as check;
        match key {
            "gravity" => self.gravity = check(key, value, false)?,
            "mass" => self.mass = check(key, value, true)?,
            "half_length" => self.half_length = check(key, value, true)?,
            "friction" => self.friction = check(key, value, false)?,
            "dt" => self.dt = check(key, value, true)?,
            "torque_limit" => self.torque_limit = check(key, value, true)?,
            "angle_limit" => self.angle_limit = check(key, value, true)?,
            _ => return Err(format!("the pendulum has no parameter '{key}'")),
        }
        Ok(())
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = |name, value, unit| Parameter { name, value, unit };
        vec![
            p("gravity", self.gravity, "m/s^2"),
            p("mass", self.mass, "kg"),
            p("half_length", self.half_length, "m"),
            p("friction", self.friction, "N m s/rad"),
            p("dt", self.dt, "s"),
            p("torque_limit", self.torque_limit, "N m"),
            p("angle_limit", self.angle_limit, "rad"),
        ]
    }
}

const STATE_NAMES: &[&str] = &["theta", "theta_dot"];

fn default_cost() -> Cost {
    Cost::diagonal(&[1.0, 0.1], &[0.01])
}

/// The inverted pendulum simulated by rapier2d: a rod on a revolute multibody joint to the
/// ground, a torque at the joint. State `[θ, θ̇]`, θ = 0 upright, counter-clockwise positive.
pub struct Pendulum {
    params: PendulumParams,
    sim: Articulation,
    x: [f64; 2],
}

impl Pendulum {
    /// A pendulum with parameters `params`, at rest upright.
    pub fn new(params: PendulumParams) -> Self {
        let p = params;
        let l = p.half_length;
        let rod = RigidBodyBuilder::dynamic().additional_mass_properties(MassProperties::new(
            Vector::ZERO,
            p.mass,
            p.mass * l * l / 3.0,
        ));
        // The pivot is at the ground's origin and at the bottom end of the rod.
        let pivot = RevoluteJointBuilder::new()
            .local_anchor1(Vector::ZERO)
            .local_anchor2(Vector::new(0.0, -l))
            .build();
        let sim = Articulation::new(p.gravity, p.dt, vec![rod], vec![pivot.into()]);
        let mut plant = Self {
            params,
            sim,
            x: [0.0; 2],
        };
        plant.sim.set_state(&[0.0], &[0.0]);
        plant
    }

    /// The parameters.
    pub fn params(&self) -> &PendulumParams {
        &self.params
    }
}

impl Plant for Pendulum {
    fn applied(&self, u: &[f64], out: &mut [f64]) {
        out[0] = self.params.torque(u[0]);
    }

    fn name(&self) -> &'static str {
        "pendulum"
    }

    fn description(&self) -> &'static str {
        "torque-limited inverted pendulum simulated by rapier2d (multibody joint, saturating torque)"
    }

    fn control_dim(&self) -> usize {
        1
    }

    fn state_names(&self) -> &'static [&'static str] {
        STATE_NAMES
    }

    fn reset(&mut self, x: &[f64]) -> Result<(), PlantError> {
        check_state(x, 2)?;
        self.sim.set_state(&x[..1], &x[1..]);
        self.x = [x[0], x[1]];
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn step(&mut self, u: &[f64]) {
        self.sim.clear_forces();
        let p = &self.params;
        self.sim
            .add_torque(0, p.torque(u[0]) - p.friction * self.x[1]);
        self.sim.step();
        let (mut q, mut v) = ([0.0], [0.0]);
        self.sim.coordinates(&mut q);
        self.sim.velocities(&mut v);
        self.x = [q[0], v[0]];
    }

    fn failed(&self) -> bool {
        self.x[0].abs() > self.params.angle_limit
    }

    fn control_bounds(&self) -> Vec<f64> {
        vec![self.params.torque_limit]
    }

    fn failure_bounds(&self) -> Vec<f64> {
        vec![self.params.angle_limit, f64::INFINITY]
    }

    fn default_cost(&self) -> Cost {
        default_cost()
    }

    fn default_x0(&self) -> Vec<f64> {
        vec![0.1, 0.0]
    }

    fn initial_spread(&self) -> Vec<f64> {
        vec![0.1, 0.1]
    }

    fn parameters(&self) -> Vec<Parameter> {
        self.params.parameters()
    }
}

/// The pendulum's equation of motion ([`PendulumParams::acceleration`]) integrated directly.
#[derive(Clone, Debug)]
pub struct PendulumModel {
    params: PendulumParams,
    integrator: Integrator,
    x: [f64; 2],
}

impl PendulumModel {
    /// The analytic pendulum with `params`, stepped by `integrator`.
    pub fn new(params: PendulumParams, integrator: Integrator) -> Self {
        Self {
            params,
            integrator,
            x: [0.0; 2],
        }
    }
}

impl Plant for PendulumModel {
    fn applied(&self, u: &[f64], out: &mut [f64]) {
        out[0] = self.params.torque(u[0]);
    }

    fn name(&self) -> &'static str {
        match self.integrator {
            Integrator::SemiImplicitEuler => "pendulum-analytic",
            Integrator::Rk4 => "pendulum-rk4",
        }
    }

    fn description(&self) -> &'static str {
        match self.integrator {
            Integrator::SemiImplicitEuler => {
                "the pendulum's textbook equation, semi-implicit Euler (rapier's scheme)"
            }
            Integrator::Rk4 => "the pendulum's textbook equation, classical RK4",
        }
    }

    fn control_dim(&self) -> usize {
        1
    }

    fn state_names(&self) -> &'static [&'static str] {
        STATE_NAMES
    }

    fn reset(&mut self, x: &[f64]) -> Result<(), PlantError> {
        check_state(x, 2)?;
        self.x = [x[0], x[1]];
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn step(&mut self, u: &[f64]) {
        let p = self.params;
        let torque = p.torque(u[0]);
        let (mut q, mut v) = ([self.x[0]], [self.x[1]]);
        integrator::step(self.integrator, p.dt, &mut q, &mut v, |q, v| {
            [p.acceleration(q[0], v[0], torque)]
        });
        self.x = [q[0], v[0]];
    }

    fn failed(&self) -> bool {
        self.x[0].abs() > self.params.angle_limit
    }

    fn control_bounds(&self) -> Vec<f64> {
        vec![self.params.torque_limit]
    }

    fn failure_bounds(&self) -> Vec<f64> {
        vec![self.params.angle_limit, f64::INFINITY]
    }

    fn default_cost(&self) -> Cost {
        default_cost()
    }

    fn default_x0(&self) -> Vec<f64> {
        vec![0.1, 0.0]
    }

    fn initial_spread(&self) -> Vec<f64> {
        vec![0.1, 0.1]
    }

    fn parameters(&self) -> Vec<Parameter> {
        self.params.parameters()
    }
}
