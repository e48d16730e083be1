//! The cart-pole of Barto, Sutton & Anderson (1983) with the parameters of Si & Wang (2001):
//! simulated by rapier2d, and its textbook equations as analytic counterparts.

use crate::integrator::{self, Integrator};
use crate::multibody::Articulation;
use crate::{check_state, Cost, Parameter, Plant, PlantError};
use rapier2d::prelude::*;

/// Physical parameters of the cart-pole. [`Default`] is Si & Wang 2001 (after Barto et al. 1983).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartPoleParams {
    /// Gravitational acceleration `g`, m/s². Default 9.8.
    pub gravity: f64,
    /// Cart mass `m_c`, kg. Default 1.0.
    pub cart_mass: f64,
    /// Pole mass `m_p`, kg. Default 0.1.
    pub pole_mass: f64,
    /// Half the pole's length `l`, m: the distance from the hinge to the pole's centre of mass.
    /// The pole is a uniform rod, inertia `m_p l²/3` about its centre. Default 0.5.
    pub pole_half_length: f64,
    /// Coulomb friction of the cart on the track, `μ_c`: a force `-μ_c sgn(ẋ)`, N. Default 0.0005.
    pub cart_friction: f64,
    /// Viscous friction of the hinge, `μ_p`: a torque `-μ_p θ̇`, N·m·s/rad. Default 0.000002.
    pub pole_friction: f64,
    /// Time step, s. Default 0.02.
    pub dt: f64,
    /// The actuator saturates at `±force_limit`, N: `F = F_max tanh(u / F_max)`. Default 10.
    pub force_limit: f64,
    /// A trial fails when `|θ|` exceeds this, rad. Default 12° = 0.2094.
    pub angle_limit: f64,
    /// A trial fails when `|x|` exceeds this, m. Default 2.4.
    pub position_limit: f64,
}

impl Default for CartPoleParams {
    fn default() -> Self {
        Self {
            gravity: 9.8,
            cart_mass: 1.0,
            pole_mass: 0.1,
            pole_half_length: 0.5,
            cart_friction: 0.0005,
            pole_friction: 0.000002,
            dt: 0.02,
            force_limit: 10.0,
            angle_limit: 12f64.to_radians(),
            position_limit: 2.4,
        }
    }
}

/// `sgn` with `sgn(0) = 0` (Barto's friction term vanishes at rest).
#[inline]
fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl CartPoleParams {
    /// The force on the cart for a control `u`: `F_max tanh(u / F_max)`.
    #[inline]
    pub fn force(&self, u: f64) -> f64 {
        self.force_limit * (u / self.force_limit).tanh()
    }

    /// The accelerations `(ẍ, θ̈)` of Barto et al. (1983) at `θ` (0 upright, positive leaning
    /// towards +x), `θ̇`, `ẋ` under the cart force `f`:
    ///
    /// `θ̈ = [g sinθ + cosθ (-f - m_p l θ̇² sinθ + μ_c sgn ẋ)/(m_c + m_p) - μ_p θ̇/(m_p l)]
    ///       / [l (4/3 - m_p cos²θ/(m_c + m_p))]`,
    /// `ẍ = [f + m_p l (θ̇² sinθ - θ̈ cosθ) - μ_c sgn ẋ] / (m_c + m_p)`.
    #[inline]
    pub fn acceleration(&self, theta: f64, theta_dot: f64, x_dot: f64, f: f64) -> (f64, f64) {
        let (s, c) = theta.sin_cos();
        let total = self.cart_mass + self.pole_mass;
        let l = self.pole_half_length;
        let friction = self.cart_friction * sgn(x_dot);
        let theta_acc = (self.gravity * s
            + c * (-f - self.pole_mass * l * theta_dot * theta_dot * s + friction) / total
            - self.pole_friction * theta_dot / (self.pole_mass * l))
            / (l * (4.0 / 3.0 - self.pole_mass * c * c / total));
        let x_acc = (f + self.pole_mass * l * (theta_dot * theta_dot * s - theta_acc * c)
            - friction)
            / total;
        (x_acc, theta_acc)
    }

    /// Sets the parameter `key` (a name of [`CartPoleParams::parameters`]) to `value`, checked.
    pub(crate) fn set(&mut self, key: &str, value: f64) -> Result<(), String> {
        use crate::check_parameter as check;
        match key {
            "gravity" => self.gravity = check(key, value, false)?,
            "cart_mass" => self.cart_mass = check(key, value, true)?,
            "pole_mass" => self.pole_mass = check(key, value, true)?,
            "pole_half_length" => self.pole_half_length = check(key, value, true)?,
            "cart_friction" => self.cart_friction = check(key, value, false)?,
            "pole_friction" => self.pole_friction = check(key, value, false)?,
            "dt" => self.dt = check(key, value, true)?,
            "force_limit" => self.force_limit = check(key, value, true)?,
            "angle_limit" => self.angle_limit = check(key, value, true)?,
            "position_limit" => self.position_limit = check(key, value, true)?,
            _ => return Err(format!("the cart-pole has no parameter '{key}'")),
        }
        Ok(())
    }

    fn failure_bounds(&self) -> Vec<f64> {
        vec![
            self.position_limit,
            f64::INFINITY,
            self.angle_limit,
            f64::INFINITY,
        ]
    }

    fn failed(&self, x: &[f64; 4]) -> bool {
        x[0].abs() > self.position_limit || x[2].abs() > self.angle_limit
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = |name, value, unit| Parameter { name, value, unit };
        vec![
            p("gravity", self.gravity, "m/s^2"),
            p("cart_mass", self.cart_mass, "kg"),
            p("pole_mass", self.pole_mass, "kg"),
            p("pole_half_length", self.pole_half_length, "m"),
            p("cart_friction", self.cart_friction, "N"),
            p("pole_friction", self.pole_friction, "N m s/rad"),
            p("dt", self.dt, "s"),
            p("force_limit", self.force_limit, "N"),
            p("angle_limit", self.angle_limit, "rad"),
            p("position_limit", self.position_limit, "m"),
        ]
    }
}

const STATE_NAMES: &[&str] = &["x", "x_dot", "theta", "theta_dot"];

fn default_cost() -> Cost {
    Cost::diagonal(&[0.25, 0.1, 25.0, 1.0], &[0.001])
}

/// The cart-pole simulated by rapier2d: a cart on a prismatic multibody joint, a pole on a
/// revolute multibody joint, a horizontal force on the cart. State `[x, ẋ, θ, θ̇]`, θ = 0
/// upright and positive when the pole leans towards +x (clockwise; rapier's angle is `-θ`).
pub struct CartPole {
    params: CartPoleParams,
    sim: Articulation,
    x: [f64; 4],
}

impl CartPole {
    /// A cart-pole with parameters `params`, at rest upright.
    pub fn new(params: CartPoleParams) -> Self {
        let p = params;
        let cart = RigidBodyBuilder::dynamic()
            // The cart does not rotate (the prismatic joint locks it); its inertia is immaterial.
            .additional_mass_properties(MassProperties::new(Vector::ZERO, p.cart_mass, 1.0));
        let l = p.pole_half_length;
        let pole = RigidBodyBuilder::dynamic().additional_mass_properties(MassProperties::new(
            Vector::ZERO,
            p.pole_mass,
            p.pole_mass * l * l / 3.0,
        ));
        let track = PrismaticJointBuilder::new(Vector::X).build();
        // The hinge is at the cart's origin and at the bottom end of the pole.
        let hinge = RevoluteJointBuilder::new()
            .local_anchor1(Vector::ZERO)
            .local_anchor2(Vector::new(0.0, -l))
            .build();
        let sim = Articulation::new(
            p.gravity,
            p.dt,
            vec![cart, pole],
            vec![track.into(), hinge.into()],
        );
        let mut plant = Self {
            params,
            sim,
            x: [0.0; 4],
        };
        plant.set([0.0; 4]);
        plant
    }

    fn set(&mut self, x: [f64; 4]) {
        self.sim.set_state(&[x[0], -x[2]], &[x[1], -x[3]]);
        self.x = x;
    }

    /// The parameters.
    pub fn params(&self) -> &CartPoleParams {
        &self.params
    }
}

impl Plant for CartPole {
    fn applied(&self, u: &[f64], out: &mut [f64]) {
        out[0] = self.params.force(u[0]);
    }

    fn name(&self) -> &'static str {
        "cartpole"
    }

    fn description(&self) -> &'static str {
        "cart-pole of Si & Wang 2001 simulated by rapier2d (multibody joints, saturating force)"
    }

    fn control_dim(&self) -> usize {
        1
    }

    fn state_names(&self) -> &'static [&'static str] {
        STATE_NAMES
    }

    fn reset(&mut self, x: &[f64]) -> Result<(), PlantError> {
        check_state(x, 4)?;
        self.set([x[0], x[1], x[2], x[3]]);
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn step(&mut self, u: &[f64]) {
        let p = &self.params;
        let f = p.force(u[0]) - p.cart_friction * sgn(self.x[1]);
        self.sim.clear_forces();
        self.sim.add_force(0, Vector::new(f, 0.0));
        // The hinge friction -μ_p θ̇ acts on the pole (rapier's angle is -θ); its reaction on
        // the cart is taken by the track, which does not let the cart rotate.
        self.sim.add_torque(1, p.pole_friction * self.x[3]);
        self.sim.step();
        let (mut q, mut v) = ([0.0; 2], [0.0; 2]);
        self.sim.coordinates(&mut q);
        self.sim.velocities(&mut v);
        self.x = [q[0], v[0], -q[1], -v[1]];
    }

    fn failed(&self) -> bool {
        self.params.failed(&self.x)
    }

    fn control_bounds(&self) -> Vec<f64> {
        vec![self.params.force_limit]
    }

    fn failure_bounds(&self) -> Vec<f64> {
        self.params.failure_bounds()
    }

    fn default_cost(&self) -> Cost {
        default_cost()
    }

    fn default_x0(&self) -> Vec<f64> {
        vec![0.0, 0.0, 0.05, 0.0]
    }

    fn initial_spread(&self) -> Vec<f64> {
        vec![0.1, 0.1, 0.05, 0.1]
    }

    fn parameters(&self) -> Vec<Parameter> {
        self.params.parameters()
    }
}

/// The cart-pole's equations of motion ([`CartPoleParams::acceleration`]) integrated directly.
#[derive(Clone, Debug)]
pub struct CartPoleModel {
    params: CartPoleParams,
    integrator: Integrator,
    x: [f64; 4],
}

impl CartPoleModel {
    /// The analytic cart-pole with `params`, stepped by `integrator`.
    pub fn new(params: CartPoleParams, integrator: Integrator) -> Self {
        Self {
            params,
            integrator,
            x: [0.0; 4],
        }
    }
}

impl Plant for CartPoleModel {
    fn applied(&self, u: &[f64], out: &mut [f64]) {
        out[0] = self.params.force(u[0]);
    }

    fn name(&self) -> &'static str {
        match self.integrator {
            Integrator::SemiImplicitEuler => "cartpole-analytic",
            Integrator::Rk4 => "cartpole-rk4",
        }
    }

    fn description(&self) -> &'static str {
        match self.integrator {
            Integrator::SemiImplicitEuler => {
                "the cart-pole's textbook equations, semi-implicit Euler (rapier's scheme)"
            }
            Integrator::Rk4 => "the cart-pole's textbook equations, classical RK4",
        }
    }

    fn control_dim(&self) -> usize {
        1
    }

    fn state_names(&self) -> &'static [&'static str] {
        STATE_NAMES
    }

    fn reset(&mut self, x: &[f64]) -> Result<(), PlantError> {
        check_state(x, 4)?;
        self.x = [x[0], x[1], x[2], x[3]];
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn step(&mut self, u: &[f64]) {
        let p = self.params;
        let f = p.force(u[0]);
        let mut q = [self.x[0], self.x[2]];
        let mut v = [self.x[1], self.x[3]];
        // Semi-implicit Euler evaluates the friction's sign at ẋ(k), as the rapier plant does.
        integrator::step(self.integrator, p.dt, &mut q, &mut v, |q, v| {
            let (xa, ta) = p.acceleration(q[1], v[1], v[0], f);
            [xa, ta]
        });
        self.x = [q[0], v[0], q[1], v[1]];
    }

    fn failed(&self) -> bool {
        self.params.failed(&self.x)
    }

    fn control_bounds(&self) -> Vec<f64> {
        vec![self.params.force_limit]
    }

    fn failure_bounds(&self) -> Vec<f64> {
        self.params.failure_bounds()
    }

    fn default_cost(&self) -> Cost {
        default_cost()
    }

    fn default_x0(&self) -> Vec<f64> {
        vec![0.0, 0.0, 0.05, 0.0]
    }

    fn initial_spread(&self) -> Vec<f64> {
        vec![0.1, 0.1, 0.05, 0.1]
    }

    fn parameters(&self) -> Vec<Parameter> {
        self.params.parameters()
    }
}
