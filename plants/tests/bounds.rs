//! The plants' bounds (`control_bounds`, `failure_bounds`) and `with_parameters`.

use edhdp_plants::{by_name, with_parameters, NAMES};

#[test]
fn bounds_have_the_plants_dimensions_and_match_failure() {
    for name in NAMES {
        let mut p = by_name(name).unwrap();
        let (m, n) = (p.state_dim(), p.control_dim());
        let fail = p.failure_bounds();
        assert_eq!(fail.len(), m, "{name}");
        assert_eq!(p.control_bounds().len(), n, "{name}");
        // Just inside every bound: no failure; just outside one: a failure.
        let inside: Vec<f64> = fail
            .iter()
            .map(|b| if b.is_finite() { b * 0.999 } else { 1e3 })
            .collect();
        p.reset(&inside).unwrap();
        assert!(!p.failed(), "{name} fails inside its bounds");
        for (i, b) in fail.iter().enumerate().filter(|(_, b)| b.is_finite()) {
            let mut x = vec![0.0; m];
            x[i] = b * 1.001;
            p.reset(&x).unwrap();
            assert!(p.failed(), "{name} does not fail past bound {i}");
        }
        // The applied control never exceeds the control bounds.
        let mut out = vec![0.0; n];
        p.applied(&vec![1e9; n], &mut out);
        for (u, b) in out.iter().zip(p.control_bounds()) {
            assert!(u.abs() <= b, "{name}: {u} past {b}");
        }
    }
    assert_eq!(by_name("cartpole").unwrap().control_bounds(), [10.0]);
    assert_eq!(by_name("linear").unwrap().control_bounds(), [f64::INFINITY]);
}

#[test]
fn with_parameters_sets_checks_and_names_what_is_wrong() {
    let p = with_parameters("cartpole-analytic", &[("cart_friction", 0.0), ("dt", 0.01)]).unwrap();
    let got: Vec<(&str, f64)> = p.parameters().iter().map(|q| (q.name, q.value)).collect();
    assert!(got.contains(&("cart_friction", 0.0)) && got.contains(&("dt", 0.01)));
    assert!(
        got.contains(&("pole_mass", 0.1)),
        "the others keep their defaults"
    );
    let p = with_parameters("pendulum", &[("torque_limit", 5.0)]).unwrap();
    assert_eq!(p.control_bounds(), [5.0]);
    for (name, over, needle) in [
        ("nope", vec![], "unknown plant"),
        ("cartpole", vec![("mass", 1.0)], "unknown parameter 'mass'"),
        (
            "cartpole",
            vec![("cart_mass", 0.0)],
            "cart_mass must be a finite number > 0",
        ),
        (
            "pendulum-rk4",
            vec![("friction", -1.0)],
            "friction must be a finite number >= 0",
        ),
        ("pendulum", vec![("dt", f64::NAN)], "finite number"),
        ("linear", vec![("a11", 1.0)], "no settable parameter"),
    ] {
        let e = with_parameters(name, &over)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(needle), "{name} {over:?}: {e}");
    }
}
