//! The sizes of an event's loops ([`Shape`]) and the shapes whose event is compiled with them
//! as constants ([`FixedShape`]), so that its loops have fixed lengths and unroll.
//!
//! Which registered plants use which fixed shape under their default protocol (`linear`: the
//! `paper` protocol; every other plant: `physics`, from its registry row's learning defaults):
//!
//! | fixed shape | `m` | `n` | `N_hc` | `N_ha` | critic inputs | plants |
//! |---|---|---|---|---|---|---|
//! | [`FixedShape::M2N1H6`] | 2 | 1 | 6 | 6 | 3 | `linear`, `pendulum`, `pendulum-analytic`, `pendulum-rk4` |
//! | [`FixedShape::M4N1H12`] | 4 | 1 | 12 | 12 | 5 | `cartpole`, `cartpole-analytic`, `cartpole-rk4` |
//! | [`FixedShape::M6N1H12`] | 6 | 1 | 12 | 12 | 7 | `double-cartpole`, `double-cartpole-analytic`, `double-cartpole-rk4` |
//!
//! Any other shape (another protocol's, such as `paper` or `si-wang` on the cart-pole, or
//! flags that change a network's size) runs the same code with the sizes read at run time: the
//! same bits, more slowly. The tests prove both claims: every fixed shape gives the bits of
//! its variable run, and every registered plant's default shape is a fixed one (a new plant
//! whose shape is not fails the test instead of running slowly unnoticed).

/// The sizes of an event's loops: `m`, `n`, `N_hc`, `N_ha` and the critic's input width
/// `cols` (`m + n`, or `m + n + 1` with a bias input).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Shape {
    /// `m`, the state dimension.
    pub(crate) m: usize,
    /// `n`, the control dimension.
    pub(crate) n: usize,
    /// `N_hc`, the critic's hidden units.
    pub(crate) nhc: usize,
    /// `N_ha`, the actor's hidden units.
    pub(crate) nha: usize,
    /// The columns of `τ_c`: `m + n`, and one more with a critic bias input.
    pub(crate) cols: usize,
}

impl Shape {
    /// The shape of networks for `m` states and `n` controls with `N_hc = nhc`, `N_ha = nha`,
    /// and a critic bias input when `bias`.
    pub(crate) const fn new(m: usize, n: usize, nhc: usize, nha: usize, bias: bool) -> Self {
        Self {
            m,
            n,
            nhc,
            nha,
            cols: m + n + bias as usize,
        }
    }

    /// The fixed shape this is, if any: whether [`Agent::step`](super::Agent::step) runs an
    /// event of this shape with its sizes as constants.
    pub(crate) fn fixed(self) -> Option<FixedShape> {
        FixedShape::ALL.into_iter().find(|f| f.shape() == self)
    }
}

/// A shape whose event runs with its sizes as compile-time constants (the table of the
/// module's doc says which plants use which). Each one is a copy of the event's code in the
/// binary; the names say the shape: `M2N1H6` is `m = 2`, `n = 1`, `N_hc = N_ha = 6`, no
/// critic bias input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FixedShape {
    /// `m = 2`, `n = 1`, `N_hc = N_ha = 6`, no critic bias: the paper's networks (§IV) on a
    /// plant of two states (the linear plant, the pendulum under `physics`).
    M2N1H6,
    /// `m = 4`, `n = 1`, `N_hc = N_ha = 12`, no critic bias: the cart-pole under `physics`.
    M4N1H12,
    /// `m = 6`, `n = 1`, `N_hc = N_ha = 12`, no critic bias: the double-pole cart under
    /// `physics`.
    M6N1H12,
}

impl FixedShape {
    /// Every fixed shape.
    pub(crate) const ALL: [FixedShape; 3] = [Self::M2N1H6, Self::M4N1H12, Self::M6N1H12];

    /// Its sizes.
    pub(crate) const fn shape(self) -> Shape {
        match self {
            Self::M2N1H6 => Shape::new(2, 1, 6, 6, false),
            Self::M4N1H12 => Shape::new(4, 1, 12, 12, false),
            Self::M6N1H12 => Shape::new(6, 1, 12, 12, false),
        }
    }
}

/// Whether an event runs its shape's fixed-size code or the variable-size one: the first
/// half of a [`Path`](super::Path).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ShapePath {
    /// The sizes as constants where the shape is a [`FixedShape`] (variable otherwise): what
    /// [`Agent::step`](super::Agent::step) runs.
    Fixed,
    /// The sizes read at run time whatever the shape, so that a test can compare the two.
    // Constructed by the tests only.
    #[cfg_attr(not(test), allow(dead_code))]
    Variable,
}
