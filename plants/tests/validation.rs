//! The rapier plants against their textbook equations: one step from many seeded random states
//! and controls, and long rollouts (for the README's accuracy figures).

use edhdp_plants::{by_name, Plant};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// The largest per-component difference after one step of `a` and `b` from the same state.
fn one_step_gap(a: &mut dyn Plant, b: &mut dyn Plant, x: &[f64], u: f64) -> Vec<f64> {
    a.reset(x).unwrap();
    b.reset(x).unwrap();
    a.step(&[u]);
    b.step(&[u]);
    a.state()
        .iter()
        .zip(b.state())
        .map(|(p, q)| (p - q).abs())
        .collect()
}

fn sample(rng: &mut Xoshiro256PlusPlus, half_widths: &[f64]) -> Vec<f64> {
    half_widths
        .iter()
        .map(|h| rng.random_range(-h..=*h))
        .collect()
}

fn worst(rapier: &str, model: &str, box_: &[f64], u_max: f64, draws: usize) -> Vec<f64> {
    let mut a = by_name(rapier).unwrap();
    let mut b = by_name(model).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2026);
    let mut worst = vec![0.0f64; box_.len()];
    for _ in 0..draws {
        let x = sample(&mut rng, box_);
        let u = rng.random_range(-u_max..=u_max);
        for (w, g) in worst
            .iter_mut()
            .zip(one_step_gap(a.as_mut(), b.as_mut(), &x, u))
        {
            *w = w.max(g);
        }
    }
    worst
}

#[test]
fn rapier_pendulum_step_is_semi_implicit_euler() {
    // A single revolute joint from a fixed root: rapier's reduced-coordinate step is
    // v' = v + dt (m g l sinθ - b v + τ)/(4 m l²/3), θ' = θ + dt v', to rounding.
    let w = worst("pendulum", "pendulum-analytic", &[3.0, 8.0], 20.0, 2000);
    assert!(w[0] < 1e-12 && w[1] < 1e-12, "worst gaps {w:?}");
}

#[test]
fn rapier_cartpole_step_matches_the_textbook_equations() {
    // Barto's equations are the exact Lagrangian dynamics of a cart and a uniform rod; rapier
    // solves the same dynamics in reduced coordinates, but treats the Coriolis (θ̇²) term
    // semi-implicitly, hence a small gap that grows with θ̇.
    let w = worst(
        "cartpole",
        "cartpole-analytic",
        &[2.4, 2.0, 0.21, 2.0],
        20.0,
        2000,
    );
    assert!(w[2] < 1e-5, "theta gap {w:?}");
    assert!(
        w[0] < 1e-5 && w[1] < 1e-3 && w[3] < 1e-3,
        "worst gaps {w:?}"
    );
}

#[test]
fn rapier_double_cartpole_step_matches_wielands_equations() {
    // Two uniform rods hinged on one cart interact only through the cart, and Wieland's
    // effective-force equations are their exact Lagrangian dynamics; rapier solves the same
    // tree in reduced coordinates (Coriolis terms semi-implicitly, as for the cart-pole), so
    // one step of each from the same state agrees to a small gap that grows with θ̇.
    let gaps = |box_: &[f64], draws| {
        worst(
            "double-cartpole",
            "double-cartpole-analytic",
            box_,
            20.0,
            draws,
        )
    };
    let w = gaps(&[2.4, 2.0, 0.6, 2.0, 0.6, 5.0], 2000);
    // At rest (θ̇ = 0, ẋ = 0: no Coriolis terms, no friction) the two agree to rounding.
    let still = gaps(&[2.4, 0.0, 0.6, 0.0, 0.6, 0.0], 500);
    assert!(still.iter().all(|g| *g < 1e-12), "gaps at rest {still:?}");
    assert!(w[2] < 1e-5 && w[4] < 1e-4, "angle gaps {w:?}");
    assert!(w[0] < 1e-5 && w[1] < 1e-3, "cart gaps {w:?}");
    assert!(w[3] < 1e-3 && w[5] < 1e-2, "rate gaps {w:?}");
}

#[test]
fn wielands_equations_with_a_massless_second_pole_are_bartos() {
    // With the short pole's mass → 0 (and no hinge friction, which divides by m₂ l₂), the
    // cart and the long pole move as Barto's single cart-pole with the same parameters.
    let d = edhdp_plants::DoubleCartPoleParams {
        short_mass: 1e-12,
        pole_friction: 0.0,
        ..Default::default()
    };
    let c = edhdp_plants::CartPoleParams {
        pole_friction: 0.0,
        ..Default::default()
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    for _ in 0..500 {
        let x = sample(&mut rng, &[2.0, 1.0, 2.0, 0.5, 1.0]);
        let [xa, ta, _] = d.acceleration(x[0], [x[1], x[3]], [x[2], x[4]], 3.0 * x[0]);
        let (bxa, bta) = c.acceleration(x[1], x[2], x[0], 3.0 * x[0]);
        assert!((xa - bxa).abs() < 1e-9 && (ta - bta).abs() < 1e-9, "{x:?}");
    }
}

#[test]
fn reset_gives_bit_identical_trajectories() {
    // Reusing a world after a reset must replay the same trajectory bit for bit.
    for name in ["cartpole", "pendulum"] {
        let mut p = by_name(name).unwrap();
        let x0 = p.default_x0();
        let run = |p: &mut dyn Plant| {
            p.reset(&x0).unwrap();
            let mut out = Vec::new();
            for k in 0..300 {
                p.step(&[((k as f64) * 0.1).sin() * 2.0]);
                out.extend_from_slice(p.state());
            }
            out
        };
        let first = run(p.as_mut());
        // Wander elsewhere, then come back.
        p.reset(&vec![0.3; x0.len()]).unwrap();
        for _ in 0..50 {
            p.step(&[5.0]);
        }
        let second = run(p.as_mut());
        assert_eq!(first, second, "{name}");
        let mut fresh = by_name(name).unwrap();
        assert_eq!(first, run(fresh.as_mut()), "{name}: fresh world");
    }
}

#[test]
fn free_pendulum_keeps_its_energy() {
    // Multibody joints hold exactly: without friction or torque, a pendulum swinging from
    // 90° keeps its amplitude over 10^4 steps (semi-implicit Euler is symplectic).
    use edhdp_plants::{Pendulum, PendulumParams};
    let mut p = Pendulum::new(PendulumParams {
        friction: 0.0,
        angle_limit: f64::INFINITY,
        ..PendulumParams::default()
    });
    p.reset(&[std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
    let mut lowest = f64::INFINITY;
    let mut highest = f64::NEG_INFINITY;
    for _ in 0..10_000 {
        p.step(&[0.0]);
        let theta = p.state()[0];
        lowest = lowest.min(theta);
        highest = highest.max(theta);
    }
    // It swings through the bottom (θ = π) to the mirror point 3π/2 and back.
    assert!(
        highest > 1.5 * std::f64::consts::PI - 0.05,
        "highest {highest}"
    );
    assert!(
        lowest > std::f64::consts::FRAC_PI_2 - 0.05,
        "lowest {lowest}"
    );
}

/// The largest per-component gap between two plants after `steps` steps of the same
/// seeded control sequence, over several initial states inside the failure limits.
fn rollout_gap(a: &str, b: &str, box_: &[f64], steps: usize) -> Vec<f64> {
    let mut pa = by_name(a).unwrap();
    let mut pb = by_name(b).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let mut worst = vec![0.0f64; box_.len()];
    for _ in 0..20 {
        let x = sample(&mut rng, box_);
        pa.reset(&x).unwrap();
        pb.reset(&x).unwrap();
        for _ in 0..steps {
            let u = rng.random_range(-2.0..=2.0);
            pa.step(&[u]);
            pb.step(&[u]);
        }
        for (w, (p, q)) in worst.iter_mut().zip(pa.state().iter().zip(pb.state())) {
            *w = w.max((p - q).abs());
        }
    }
    worst
}

#[test]
fn accuracy_against_rk4() {
    // Not a bound on rapier but a record of how far a dt = 0.02 s semi-implicit Euler step is
    // from RK4 (run with --nocapture to see the figures the README quotes).
    let cp = [0.5, 0.5, 0.1, 0.5];
    let pd = [0.3, 0.5];
    for (rapier, analytic, rk4, box_) in [
        ("cartpole", "cartpole-analytic", "cartpole-rk4", &cp[..]),
        ("pendulum", "pendulum-analytic", "pendulum-rk4", &pd[..]),
    ] {
        let one_sie = worst(rapier, analytic, box_, 10.0, 1000);
        let one_rk4 = worst(rapier, rk4, box_, 10.0, 1000);
        let roll_sie = rollout_gap(rapier, analytic, box_, 50);
        let roll_rk4 = rollout_gap(rapier, rk4, box_, 50);
        let e = |v: &[f64]| {
            v.iter()
                .map(|g| format!("{g:.1e}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        println!(
            "{rapier}: one step vs semi-implicit [{}], vs RK4 [{}]",
            e(&one_sie),
            e(&one_rk4)
        );
        println!(
            "{rapier}: 50 steps (1 s) vs semi-implicit [{}], vs RK4 [{}]",
            e(&roll_sie),
            e(&roll_rk4)
        );
        // Semi-implicit Euler is first order: one step is O(dt²) = O(4e-4) from RK4.
        assert!(one_rk4.iter().all(|g| *g < 0.05), "{rapier}: {one_rk4:?}");
        assert!(
            one_sie.iter().zip(&one_rk4).all(|(s, r)| s <= r),
            "{rapier}"
        );
    }
}

#[test]
fn set_parameter_changes_the_physics_and_names_bad_input() {
    // An ideal actuator (saturate = 0) passes the command through: F = u, so 10 N gives the
    // cart-pole's free-body acceleration; the tanh actuator gives F_max tanh(1) instead. Both
    // twins agree, and unknown names or out-of-range values are errors that name them.
    for name in ["cartpole", "cartpole-analytic"] {
        let mut p = edhdp_plants::by_name(name).unwrap();
        let mut f = [0.0];
        p.applied(&[10.0], &mut f);
        assert!((f[0] - 10.0 * 1f64.tanh()).abs() < 1e-12, "{name}");
        p.set_parameter("saturate", 0.0).unwrap();
        p.applied(&[10.0], &mut f);
        assert_eq!(f[0], 10.0, "{name}");
        assert!(p
            .parameters()
            .iter()
            .any(|q| q.name == "saturate" && q.value == 0.0));
        assert_eq!(
            p.state(),
            &[0.0; 4],
            "{name}: a set parameter puts the plant at rest"
        );
        let e = p.set_parameter("saturate", 0.5).unwrap_err().to_string();
        assert!(e.contains("saturate"), "{e}");
        let e = p.set_parameter("pole_mass", -1.0).unwrap_err().to_string();
        assert!(e.contains("pole_mass") && e.contains("> 0"), "{e}");
        let e = p.set_parameter("colour", 1.0).unwrap_err().to_string();
        assert!(e.contains("colour") && e.contains("known: gravity"), "{e}");
    }
    let mut p = edhdp_plants::by_name("pendulum").unwrap();
    p.set_parameter("mass", 2.0).unwrap();
    assert!(p
        .parameters()
        .iter()
        .any(|q| q.name == "mass" && q.value == 2.0));
    let e = edhdp_plants::by_name("linear")
        .unwrap()
        .set_parameter("a", 1.0)
        .unwrap_err();
    assert!(e.to_string().contains("no settable parameter"), "{e}");
}
