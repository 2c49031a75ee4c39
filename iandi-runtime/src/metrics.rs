//! Performance metrics of sampled signals `(t, y)`: settling time, overshoot,
//! IAE, ISE, peak magnitude, final error.
//!
//! Every function validates its input (equal, non-zero lengths; finite,
//! non-decreasing time) and returns a [`MetricError`] instead of panicking.
//!
//! ```
//! use iandi_runtime::metrics;
//!
//! // first-order step response y = 1 − e^{−t/τ}, τ = 0.5
//! let t: Vec<f64> = (0..=4000).map(|i| i as f64 * 1e-3).collect();
//! let y: Vec<f64> = t.iter().map(|&t| 1.0 - (-t / 0.5).exp()).collect();
//! let ts = metrics::settling_time(&t, &y, 1.0, 0.02)?.unwrap();
//! assert!((ts - 0.5 * 50f64.ln()).abs() < 1e-6); // e^{−t/τ} = 0.02
//! assert_eq!(metrics::overshoot(&t, &y, 1.0)?, 0.0);
//! let e: Vec<f64> = y.iter().map(|v| 1.0 - v).collect();
//! assert!((metrics::iae(&t, &e)? - 0.5 * (1.0 - (-8.0f64).exp())).abs() < 1e-6);
//! # Ok::<(), metrics::MetricError>(())
//! ```

/// Why a metric could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MetricError {
    /// No samples.
    #[error("empty signal")]
    Empty,
    /// `t` and `y` differ in length.
    #[error("time has {t} samples, signal has {y}")]
    LengthMismatch {
        /// Length of `t`.
        t: usize,
        /// Length of `y`.
        y: usize,
    },
    /// A non-finite value (time or signal) at sample `index`.
    #[error("non-finite value at sample {index}")]
    NonFinite {
        /// Sample index.
        index: usize,
    },
    /// Time decreases at sample `index`.
    #[error("time decreases at sample {index}")]
    NotMonotonic {
        /// Sample index.
        index: usize,
    },
    /// The metric is undefined for these arguments (e.g. a zero step for overshoot).
    #[error("undefined: {0}")]
    Undefined(&'static str),
}

fn validate(t: &[f64], y: &[f64]) -> Result<(), MetricError> {
    if t.len() != y.len() {
        return Err(MetricError::LengthMismatch {
            t: t.len(),
            y: y.len(),
        });
    }
    if t.is_empty() {
        return Err(MetricError::Empty);
    }
    for i in 0..t.len() {
        if !t[i].is_finite() || !y[i].is_finite() {
            return Err(MetricError::NonFinite { index: i });
        }
        if i > 0 && t[i] < t[i - 1] {
            return Err(MetricError::NotMonotonic { index: i });
        }
    }
    Ok(())
}

/// Settling time: the last time the signal is outside the band
/// `|y − target| ≤ band` (textbook definition; crossings located by linear
/// interpolation between samples). `Ok(Some(t[0]))` if it never leaves the
/// band; `Ok(None)` if it is still outside at the last sample.
///
/// For a relative band (the usual 2 %), pass `band = 0.02 · |target − y0|`.
pub fn settling_time(
    t: &[f64],
    y: &[f64],
    target: f64,
    band: f64,
) -> Result<Option<f64>, MetricError> {
    validate(t, y)?;
    if !(target.is_finite() && band.is_finite() && band >= 0.0) {
        return Err(MetricError::Undefined(
            "target and band must be finite, band >= 0",
        ));
    }
    let dev = |i: usize| (y[i] - target).abs();
    let Some(last_out) = (0..y.len()).rev().find(|&i| dev(i) > band) else {
        return Ok(Some(t[0]));
    };
    if last_out + 1 == y.len() {
        return Ok(None);
    }
    // Crossing of |y - target| = band between last_out and last_out + 1.
    let (i, j) = (last_out, last_out + 1);
    let (yi, yj) = (y[i] - target, y[j] - target);
    // The edge crossed: +band if yi is above, -band below.
    let edge = if yi > 0.0 { band } else { -band };
    let frac = if yj == yi {
        1.0
    } else {
        ((edge - yi) / (yj - yi)).clamp(0.0, 1.0)
    };
    Ok(Some(t[i] + frac * (t[j] - t[i])))
}

/// Overshoot in percent of the step `target − y[0]`: how far the signal goes
/// beyond the target in the direction of the step (0 if it never does).
pub fn overshoot(t: &[f64], y: &[f64], target: f64) -> Result<f64, MetricError> {
    validate(t, y)?;
    let step = target - y[0];
    if !target.is_finite() || step == 0.0 {
        return Err(MetricError::Undefined("overshoot needs target != y[0]"));
    }
    let beyond = y
        .iter()
        .map(|&v| (v - target) * step.signum())
        .fold(0.0, f64::max);
    Ok(100.0 * beyond / step.abs())
}

/// Integral of the absolute error `∫|e| dt`, exact for the piecewise-linear
/// interpolant (zero crossings inside an interval are located).
pub fn iae(t: &[f64], e: &[f64]) -> Result<f64, MetricError> {
    validate(t, e)?;
    let mut s = 0.0;
    for i in 1..t.len() {
        let dt = t[i] - t[i - 1];
        let (a, b) = (e[i - 1], e[i]);
        if a * b >= 0.0 {
            s += 0.5 * dt * (a.abs() + b.abs());
        } else {
            // |linear| over the interval: two triangles
            s += 0.5 * dt * (a * a + b * b) / (a.abs() + b.abs());
        }
    }
    Ok(s)
}

/// Integral of the squared error `∫e² dt` (trapezoidal rule).
pub fn ise(t: &[f64], e: &[f64]) -> Result<f64, MetricError> {
    validate(t, e)?;
    Ok((1..t.len())
        .map(|i| 0.5 * (t[i] - t[i - 1]) * (e[i - 1].powi(2) + e[i].powi(2)))
        .sum())
}

/// Integral of time-weighted absolute error `∫ t|e| dt` (trapezoidal rule).
pub fn itae(t: &[f64], e: &[f64]) -> Result<f64, MetricError> {
    validate(t, e)?;
    Ok((1..t.len())
        .map(|i| 0.5 * (t[i] - t[i - 1]) * (t[i - 1] * e[i - 1].abs() + t[i] * e[i].abs()))
        .sum())
}

/// Largest magnitude `max |u|` (e.g. peak control effort).
pub fn peak_abs(t: &[f64], u: &[f64]) -> Result<f64, MetricError> {
    validate(t, u)?;
    Ok(u.iter().fold(0.0, |m, v| m.max(v.abs())))
}

/// Largest magnitude of `u` from time `t_from` on (e.g. after a transient).
pub fn peak_abs_after(t: &[f64], u: &[f64], t_from: f64) -> Result<f64, MetricError> {
    validate(t, u)?;
    let i0 = t.partition_point(|&v| v < t_from);
    if i0 >= t.len() {
        return Err(MetricError::Undefined("no samples after t_from"));
    }
    Ok(u[i0..].iter().fold(0.0, |m, v| m.max(v.abs())))
}

/// `|y(t_end) − target|`.
pub fn final_error(t: &[f64], y: &[f64], target: f64) -> Result<f64, MetricError> {
    validate(t, y)?;
    if !target.is_finite() {
        return Err(MetricError::Undefined("target must be finite"));
    }
    Ok((y[y.len() - 1] - target).abs())
}

/// Root-mean-square value of `y` over time (trapezoidal), `sqrt(∫y² dt / T)`.
pub fn rms(t: &[f64], y: &[f64]) -> Result<f64, MetricError> {
    let span = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
    let s = ise(t, y)?;
    if span <= 0.0 {
        return Err(MetricError::Undefined("rms needs a time span > 0"));
    }
    Ok((s / span).sqrt())
}
