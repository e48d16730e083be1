//! A rapier2d world holding one articulated chain (reduced coordinates), with exact resets.

use rapier2d::prelude::*;

/// Most free axes a chain may have.
pub const MAX_DOFS: usize = 8;

/// A rapier world whose only dynamics is one multibody rooted at a fixed ground body.
///
/// The chain's generalized coordinates `q` and velocities `v` (one per free joint axis, in
/// insertion order) are its state; [`Articulation::set_state`] puts it exactly there.
pub struct Articulation {
    pub(crate) world: PhysicsWorld,
    /// Links, from the first moving body to the last.
    pub(crate) links: Vec<RigidBodyHandle>,
    /// The joint of the last link: it names the multibody.
    joint: MultibodyJointHandle,
}

impl Articulation {
    /// A world with gravity `-gravity` along y, time step `dt`, one solver iteration (no
    /// constraints to iterate on: multibody joints hold exactly), and `links` joined in a chain
    /// to a fixed ground body by `joints` (`joints[i]` joins `links[i]` to its parent).
    pub fn new(
        gravity: f64,
        dt: f64,
        links: Vec<RigidBodyBuilder>,
        joints: Vec<GenericJoint>,
    ) -> Self {
        let parents: Vec<Option<usize>> = (0..links.len()).map(|i| i.checked_sub(1)).collect();
        Self::tree(gravity, dt, links, joints, &parents)
    }

    /// [`Articulation::new`] for a tree: `joints[i]` joins `links[i]` to `links[parents[i]]`,
    /// or to the ground where `parents[i]` is `None`; a parent comes before its children.
    pub fn tree(
        gravity: f64,
        dt: f64,
        links: Vec<RigidBodyBuilder>,
        joints: Vec<GenericJoint>,
        parents: &[Option<usize>],
    ) -> Self {
        assert_eq!(links.len(), joints.len());
        assert_eq!(links.len(), parents.len());
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, -gravity);
        world.integration_parameters.dt = dt;
        world.integration_parameters.num_solver_iterations = 1;
        let ground = world.insert_body(RigidBodyBuilder::fixed());
        let mut handles: Vec<RigidBodyHandle> = Vec::new();
        let mut last = None;
        for ((body, joint), parent) in links.into_iter().zip(joints).zip(parents) {
            let parent = match parent {
                Some(i) => handles[*i],
                None => ground,
            };
            let h = world.insert_body(body.can_sleep(false));
            last = world.insert_multibody_joint(parent, h, joint);
            handles.push(h);
        }
        let joint = last.expect("a chain of at least one link");
        let mut a = Self {
            world,
            links: handles,
            joint,
        };
        // Until forward kinematics runs, rapier counts the fixed root as a free body (3 extra
        // generalized coordinates); settle the root type now.
        let w = &mut a.world;
        chain_mut(&mut w.multibody_joints, a.joint).forward_kinematics(&w.bodies, true);
        // rapier gives angular axes a default damping of 0.1, and treats damping implicitly;
        // the plants apply their friction as explicit forces, as the textbook equations do.
        a.multibody_mut().damping_mut().fill(0.0);
        a
    }

    fn multibody_mut(&mut self) -> &mut Multibody {
        chain_mut(&mut self.world.multibody_joints, self.joint)
    }

    fn multibody(&self) -> &Multibody {
        self.world
            .multibody_joints
            .get(self.joint)
            .expect("the chain's joint exists")
            .0
    }

    /// The generalized coordinates, one per free axis (metres or radians, counter-clockwise).
    pub fn coordinates(&self, q: &mut [f64]) {
        let mb = self.multibody();
        let mut i = 0;
        for link in mb.links().skip(1) {
            let joint = link.joint();
            let coords = joint.coords();
            let locked = joint.data.locked_axes.bits();
            for axis in 0..3 {
                if locked & (1 << axis) == 0 {
                    q[i] = coords[axis];
                    i += 1;
                }
            }
        }
    }

    /// The generalized velocities, one per free axis.
    pub fn velocities(&self, v: &mut [f64]) {
        v.copy_from_slice(self.multibody().generalized_velocity().as_slice());
    }

    /// Puts the chain exactly at coordinates `q` with velocities `v`, and its bodies where
    /// forward kinematics puts them.
    /// At most [`MAX_DOFS`] axes; does not allocate.
    pub fn set_state(&mut self, q: &[f64], v: &[f64]) {
        let n = q.len();
        let mut back = [0.0; MAX_DOFS];
        self.coordinates(&mut back[..n]);
        // Two displacements, to zero and then to q, so that q is hit exactly (q0 + (q - q0)
        // need not round to q).
        for c in &mut back[..n] {
            *c = -*c;
        }
        let back = &back[..n];
        let world = &mut self.world;
        let mb = chain_mut(&mut world.multibody_joints, self.joint);
        mb.apply_displacements(back);
        mb.apply_displacements(q);
        mb.generalized_velocity_mut().copy_from_slice(v);
        mb.forward_kinematics(&world.bodies, false);
        mb.update_rigid_bodies(&mut world.bodies, true);
    }

    /// Clears the forces and torques of every link.
    #[inline]
    pub fn clear_forces(&mut self) {
        for h in &self.links {
            let rb = &mut self.world.bodies[*h];
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
    }

    /// Adds a force (N) to link `i`, at its centre of mass.
    #[inline]
    pub fn add_force(&mut self, i: usize, f: Vector) {
        self.world.bodies[self.links[i]].add_force(f, false);
    }

    /// Adds a torque (N·m, counter-clockwise) to link `i`.
    #[inline]
    pub fn add_torque(&mut self, i: usize, t: f64) {
        self.world.bodies[self.links[i]].add_torque(t, false);
    }

    /// Advances the world by one step.
    #[inline]
    pub fn step(&mut self) {
        self.world.step();
    }
}

/// The multibody of the chain whose last link's joint is `joint`, borrowed apart from the
/// world's other sets (its bodies).
fn chain_mut(joints: &mut MultibodyJointSet, joint: MultibodyJointHandle) -> &mut Multibody {
    joints.get_mut(joint).expect("the chain's joint exists").0
}
