//! The boost converter as the simulator sees it: the averaged model (32) and
//! the switched circuit (ideal transistor and diode), with parameter steps and
//! an optional parasitic inductor resistance `r_L` the controller does not know.
//!
//! States here are in the paper's order `[x, y]` = `[inductor current (A),
//! output voltage (V)]`.
//!
//! Switch convention of (32): `u ∈ [ε, 1]` multiplies `y` in the inductor
//! equation, i.e. `u` is the fraction of each PWM period in which the transistor
//! is *open* and the diode conducts (`u = 1`: no boosting, `y = E` in steady
//! state; in steady state `y = E/u`). Within period `[kT, (k+1)T)` the
//! transistor is closed on `[kT, kT + (1 − u)T)` and open for the rest.

/// Physical parameters (SI units) of one converter and its load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circuit {
    /// Inductance `L` (H).
    pub l: f64,
    /// Capacitance `C` (F).
    pub c: f64,
    /// Load resistance `R` (Ω).
    pub r: f64,
    /// Input voltage `E` (V).
    pub e: f64,
    /// Parasitic series resistance of the inductor `r_L` (Ω), 0 in the model (32).
    pub r_l: f64,
}

/// The paper's converter: `C = 94 µF`, `L = 1.36 mH`, `R = 120 Ω`, `E = 10 V`.
pub const PAPER: Circuit = Circuit {
    l: 1.36e-3,
    c: 94e-6,
    r: 120.0,
    e: 10.0,
    r_l: 0.0,
};

/// PWM switching frequency (Hz).
pub const F_PWM: f64 = 20e3;

impl Circuit {
    /// Averaged model (32) (with `r_L`): `L ẋ = −u y + E − r_L x`, `C ẏ = −y/R + u x`.
    #[inline(always)]
    pub fn averaged(&self, s: &[f64; 2], u: f64) -> [f64; 2] {
        let (x, y) = (s[0], s[1]);
        [
            (-u * y + self.e - self.r_l * x) / self.l,
            (-y / self.r + u * x) / self.c,
        ]
    }

    /// Switched circuit with the transistor closed (`on = true`: the inductor
    /// charges from `E`, the diode blocks) or open (the diode conducts while the
    /// current is positive). The inductor current cannot reverse: with the
    /// transistor open and `x <= 0` the diode blocks unless `E > y`
    /// (discontinuous conduction).
    #[inline(always)]
    pub fn switched(&self, s: &[f64; 2], on: bool) -> [f64; 2] {
        let (x, y) = (s[0], s[1]);
        if on {
            [(self.e - self.r_l * x) / self.l, -y / (self.r * self.c)]
        } else {
            let di = (self.e - y - self.r_l * x) / self.l;
            if x <= 0.0 && di <= 0.0 {
                [0.0, -y / (self.r * self.c)]
            } else {
                [di, (-y / self.r + x) / self.c]
            }
        }
    }

    /// Steady state `[x, y]` of the averaged model at output voltage `y`
    /// (`r_L = 0`): `u = E/y`, `x = y²/(R E)`.
    pub fn steady_state(&self, y: f64) -> [f64; 2] {
        [y * y / (self.r * self.e), y]
    }
}

/// A piecewise-constant signal: `before` until `at`, `after` from `at` on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Value before the step.
    pub before: f64,
    /// Value from the step on.
    pub after: f64,
    /// Step time (s); `f64::INFINITY` for a constant.
    pub at: f64,
}

impl Step {
    /// A constant signal.
    pub const fn constant(v: f64) -> Self {
        Self {
            before: v,
            after: v,
            at: f64::INFINITY,
        }
    }
    /// Value at time `t`.
    #[inline(always)]
    pub fn at_time(&self, t: f64) -> f64 {
        if t < self.at {
            self.before
        } else {
            self.after
        }
    }
}
