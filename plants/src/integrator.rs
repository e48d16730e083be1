//! Time stepping for the analytic counterparts of the physics plants: semi-implicit Euler (what
//! rapier does) and classical RK4.

/// How an analytic plant advances its equations of motion over one step of `dt`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// `v' = v + dt·a(q, v)`, then `q' = q + dt·v'`: rapier's scheme for multibodies.
    SemiImplicitEuler,
    /// Classical fourth-order Runge-Kutta on `(q, v)`: the reference for accuracy.
    Rk4,
}

/// One step of a second-order system with `N` coordinates `q`, velocities `v` and
/// accelerations `accel(q, v)`.
#[inline]
pub fn step<const N: usize>(
    integrator: Integrator,
    dt: f64,
    q: &mut [f64; N],
    v: &mut [f64; N],
    accel: impl Fn(&[f64; N], &[f64; N]) -> [f64; N],
) {
    match integrator {
        Integrator::SemiImplicitEuler => {
            let a = accel(q, v);
            for i in 0..N {
                v[i] += dt * a[i];
                q[i] += dt * v[i];
            }
        }
        Integrator::Rk4 => {
            let shift = |base: &[f64; N], d: &[f64; N], h: f64| -> [f64; N] {
                let mut out = *base;
                for i in 0..N {
                    out[i] += h * d[i];
                }
                out
            };
            let k1v = accel(q, v);
            let k1q = *v;
            let (q2, v2) = (shift(q, &k1q, 0.5 * dt), shift(v, &k1v, 0.5 * dt));
            let k2v = accel(&q2, &v2);
            let k2q = v2;
            let (q3, v3) = (shift(q, &k2q, 0.5 * dt), shift(v, &k2v, 0.5 * dt));
            let k3v = accel(&q3, &v3);
            let k3q = v3;
            let (q4, v4) = (shift(q, &k3q, dt), shift(v, &k3v, dt));
            let k4v = accel(&q4, &v4);
            let k4q = v4;
            for i in 0..N {
                q[i] += dt / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
                v[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_integrates_a_harmonic_oscillator_to_fourth_order() {
        // q'' = -q from q = 1, v = 0: q(t) = cos t. Halving dt divides RK4's error by about 16.
        let err = |dt: f64| {
            let (mut q, mut v) = ([1.0], [0.0]);
            let steps = (1.0 / dt).round() as usize;
            for _ in 0..steps {
                step(Integrator::Rk4, dt, &mut q, &mut v, |q, _| [-q[0]]);
            }
            (q[0] - 1.0f64.cos()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((14.0..18.0).contains(&ratio), "ratio {ratio}");
    }

    #[test]
    fn semi_implicit_euler_updates_velocity_first() {
        let (mut q, mut v) = ([0.0], [1.0]);
        step(
            Integrator::SemiImplicitEuler,
            0.1,
            &mut q,
            &mut v,
            |_, _| [2.0],
        );
        assert_eq!(v, [1.2]);
        assert_eq!(q, [0.1 * 1.2]);
    }
}
