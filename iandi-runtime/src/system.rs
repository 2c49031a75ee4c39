//! The seam between generated code, hand-written plants and the integrators.
//!
//! States are fixed-size `[f64; N]` arrays (allocation-free, `Copy`); the
//! integrators only see them through the [`State`] trait, so other fixed-size
//! containers can be used too.

/// A fixed-size real vector the integrators can work on without allocating.
pub trait State: Copy + Clone + core::fmt::Debug + PartialEq + 'static {
    /// Number of entries.
    const DIM: usize;
    /// All entries zero.
    fn zeros() -> Self;
    /// The entries as a slice.
    fn as_slice(&self) -> &[f64];
    /// The entries as a mutable slice.
    fn as_mut_slice(&mut self) -> &mut [f64];
    /// Builds a state from a slice of exactly `DIM` entries (`None` otherwise).
    fn from_slice(values: &[f64]) -> Option<Self> {
        if values.len() != Self::DIM {
            return None;
        }
        let mut s = Self::zeros();
        s.as_mut_slice().copy_from_slice(values);
        Some(s)
    }
}

impl<const N: usize> State for [f64; N] {
    const DIM: usize = N;
    #[inline(always)]
    fn zeros() -> Self {
        [0.0; N]
    }
    #[inline(always)]
    fn as_slice(&self) -> &[f64] {
        self
    }
    #[inline(always)]
    fn as_mut_slice(&mut self) -> &mut [f64] {
        self
    }
}

/// An ordinary differential equation `ẋ = f(t, x)` over a fixed-size state.
///
/// `rhs` writes into an out-parameter so that nothing is allocated per step.
pub trait OdeSystem {
    /// The state vector.
    type State: State;
    /// Evaluates `dx = f(t, x)`.
    fn rhs(&self, t: f64, x: &Self::State, dx: &mut Self::State);

    /// Called by every driver at the initial state and after every accepted
    /// step; an `Err(message)` stops the simulation with
    /// [`SimError::Plant`](crate::SimError::Plant) at that time.
    ///
    /// Plants use it to report conditions the equations cannot express, e.g.
    /// a robot arm whose Jacobian became near-singular. The default accepts
    /// every state (and compiles to nothing).
    #[inline(always)]
    fn check(&self, t: f64, x: &Self::State) -> Result<(), String> {
        let _ = (t, x);
        Ok(())
    }
}

impl<S: OdeSystem + ?Sized> OdeSystem for &S {
    type State = S::State;
    #[inline(always)]
    fn rhs(&self, t: f64, x: &Self::State, dx: &mut Self::State) {
        (**self).rhs(t, x, dx)
    }
    #[inline(always)]
    fn check(&self, t: f64, x: &Self::State) -> Result<(), String> {
        (**self).check(t, x)
    }
}
