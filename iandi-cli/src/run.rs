//! `iandi simulate|sweep FILE`: the values of a run (`--theta`, `--x0`,
//! `--theta-hat`, `--set`, ranges for sweeps), the run-time closed loop
//! integrated, recorded and written.

use crate::file::did_you_mean;
use crate::CliError;
use iandi_interp::{with_dim, Fixed, Loop, Model, Values};
use iandi_runtime::{solve_dense, Dopri5, Method, Output, Recording, Rk4, Rng, State, Tsit5};
use std::sync::Arc;

/// A value given on the command line: a number, or a range `a..b` (sweeps
/// draw uniformly from it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Fixed(f64),
    Range(f64, f64),
}

impl Value {
    fn draw(self, rng: &mut Rng) -> f64 {
        match self {
            Value::Fixed(v) => v,
            Value::Range(a, b) => rng.range(a, b),
        }
    }
    fn mid(self) -> f64 {
        match self {
            Value::Fixed(v) => v,
            Value::Range(a, b) => 0.5 * (a + b),
        }
    }
}

fn number(flag: &str, name: &str, s: &str) -> Result<f64, CliError> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| CliError::Usage(format!("--{flag}: `{name}={s}`: `{s}` is not a number")))?;
    if !v.is_finite() {
        return Err(CliError::Usage(format!(
            "--{flag}: `{name}={s}`: the value must be a finite number"
        )));
    }
    Ok(v)
}

/// `a[2]` is the element symbol `a_2` (the design's naming rule).
pub fn element_name(name: &str) -> String {
    match name.strip_suffix(']').and_then(|n| n.split_once('[')) {
        Some((base, i)) if i.trim().parse::<usize>().is_ok() => {
            format!("{}_{}", base.trim(), i.trim())
        }
        _ => name.trim().to_string(),
    }
}

/// Parses `NAME=V,NAME=V,…` (every occurrence of the flag); `ranges` allows
/// `NAME=A..B`. A name given twice, a missing `=`, a value that is not a
/// finite number: a usage error naming the flag.
pub fn assignments(
    flag: &str,
    items: &[String],
    ranges: bool,
) -> Result<Vec<(String, Value)>, CliError> {
    let mut out: Vec<(String, Value)> = Vec::new();
    for item in items {
        for part in item.split(',').filter(|p| !p.trim().is_empty()) {
            let Some((name, v)) = part.split_once('=') else {
                return Err(CliError::Usage(format!(
                    "--{flag}: `{part}` is not NAME=VALUE (e.g. --{flag} a=1.5,b=-2)"
                )));
            };
            let name = element_name(name);
            if name.is_empty() {
                return Err(CliError::Usage(format!("--{flag}: `{part}` has no name")));
            }
            let value = match v.split_once("..") {
                Some((a, b)) if ranges => {
                    let (a, b) = (number(flag, &name, a)?, number(flag, &name, b)?);
                    if a > b {
                        return Err(CliError::Usage(format!(
                            "--{flag}: `{part}`: the range is empty ({a} > {b})"
                        )));
                    }
                    Value::Range(a, b)
                }
                Some(_) => {
                    return Err(CliError::Usage(format!(
                        "--{flag}: `{part}`: ranges are for `iandi sweep`; give one number"
                    )))
                }
                None => Value::Fixed(number(flag, &name, v)?),
            };
            if out.iter().any(|(n, _)| *n == name) {
                return Err(CliError::Usage(format!(
                    "--{flag}: `{name}` is given twice"
                )));
            }
            out.push((name, value));
        }
    }
    Ok(out)
}

/// The command line's values for a run, per flag.
#[derive(Debug, Clone, Default)]
pub struct Given {
    pub theta: Vec<String>,
    pub x0: Vec<String>,
    pub theta_hat: Vec<String>,
    pub set: Vec<String>,
}

/// Every value of a run, resolved against the design: fixed or drawn per run.
#[derive(Debug, Clone)]
pub struct Plan {
    pub model: Arc<Model>,
    params: Vec<Value>,
    theta: Vec<Value>,
    /// `None`: the nominal value under the run's parameters.
    uncertain: Vec<Option<Value>>,
    /// `[x, θ̂]`.
    x0: Vec<Value>,
    /// Names of the values drawn from ranges, in draw order.
    pub varied: Vec<String>,
}

/// One of the run's value slots.
#[derive(Clone, Copy)]
enum Target {
    Param(usize),
    Theta(usize),
    Uncertain(usize),
    X0(usize),
}

fn unknown(flag: &str, name: &str, valid: &[String]) -> CliError {
    let list = if valid.is_empty() {
        "the design has none".to_string()
    } else {
        format!("valid names: {}", valid.join(", "))
    };
    CliError::Usage(format!(
        "--{flag}: `{name}` is not a name of this flag{}; {list}",
        did_you_mean(name, valid.iter().map(String::as_str))
    ))
}

/// Parses one flag's `NAME=V,…` ([`assignments`]) and looks every name up
/// in `table` (name, what it sets): an unknown name is a usage error listing
/// the valid names and suggesting close ones. One implementation for design
/// files and the built-in examples.
pub fn resolve<T: Copy>(
    flag: &str,
    items: &[String],
    table: &[(String, T)],
    ranges: bool,
) -> Result<Vec<(String, T, Value)>, CliError> {
    let mut out = Vec::new();
    for (name, v) in assignments(flag, items, ranges)? {
        let Some(&(_, target)) = table.iter().find(|(n, _)| *n == name) else {
            let mut valid: Vec<String> = table.iter().map(|(n, _)| n.clone()).collect();
            valid.dedup();
            return Err(unknown(flag, &name, &valid));
        };
        out.push((name, target, v));
    }
    Ok(out)
}

impl Plan {
    /// Resolves the flags against `model`; unknown names suggest close ones;
    /// the true unknowns and the initial states must all be given (the error
    /// lists what is missing); θ̂(0) defaults to 0, the uncertain constants
    /// to their nominal values, the parameters to the design's values.
    pub fn new(model: Arc<Model>, g: &Given, ranges: bool) -> Result<Plan, CliError> {
        let m = &*model;
        let mut params: Vec<Option<Value>> = m
            .params
            .iter()
            .map(|p| p.default.is_finite().then_some(Value::Fixed(p.default)))
            .collect();
        let mut theta: Vec<Option<Value>> = vec![None; m.q];
        let mut uncertain: Vec<Option<Value>> = vec![None; m.uncertain.len()];
        let mut x0: Vec<Option<Value>> = vec![None; m.dim()];
        for v in &mut x0[m.n..] {
            *v = Some(Value::Fixed(0.0));
        }
        let mut varied = Vec::new();

        // --set: parameters (known constants, gains, nominals)
        let set_names: Vec<String> = m.params.iter().map(|p| p.name.clone()).collect();
        // --theta: the true unknowns and uncertain constants
        let mut theta_names: Vec<(String, Target)> = m
            .unknowns
            .iter()
            .map(|(n, i)| (n.clone(), Target::Theta(*i)))
            .collect();
        theta_names.extend(
            m.uncertain
                .iter()
                .enumerate()
                .map(|(i, (n, _))| (n.clone(), Target::Uncertain(i))),
        );
        // --x0: the states; --theta-hat: θ̂ by its name or the estimated quantity's
        let x0_names: Vec<(String, Target)> = m
            .channels
            .states
            .iter()
            .enumerate()
            .map(|(k, n)| (n.clone(), Target::X0(k)))
            .collect();
        let mut hat_names: Vec<(String, Target)> = m
            .channels
            .theta_hat
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), Target::X0(m.n + i)))
            .collect();
        hat_names.extend(
            m.estimated
                .iter()
                .enumerate()
                .map(|(i, n)| (n.clone(), Target::X0(m.n + i))),
        );
        let set_targets: Vec<(String, Target)> = set_names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), Target::Param(i)))
            .collect();

        for (flag, items, table) in [
            ("set", &g.set, &set_targets),
            ("theta", &g.theta, &theta_names),
            ("x0", &g.x0, &x0_names),
            ("theta-hat", &g.theta_hat, &hat_names),
        ] {
            for (name, target, v) in resolve(flag, items, table, ranges)? {
                if matches!(v, Value::Range(..)) {
                    varied.push(name.clone());
                }
                match target {
                    Target::Param(i) => params[i] = Some(v),
                    Target::Theta(i) => theta[i] = Some(v),
                    Target::Uncertain(i) => uncertain[i] = Some(v),
                    Target::X0(k) => x0[k] = Some(v),
                }
            }
        }

        // Every missing value at once, each flag with an example.
        let missing = |flag: &str, names: Vec<&str>| -> Option<String> {
            (!names.is_empty()).then(|| {
                format!(
                    "missing {flag}: {} (e.g. --{flag} {}=…)",
                    names.join(", "),
                    names[0]
                )
            })
        };
        let all_missing: Vec<String> = [
            missing(
                "set",
                m.params
                    .iter()
                    .zip(&params)
                    .filter(|(_, v)| v.is_none())
                    .map(|(p, _)| p.name.as_str())
                    .collect(),
            ),
            missing(
                "theta",
                m.unknowns
                    .iter()
                    .filter(|(_, i)| theta[*i].is_none())
                    .map(|(n, _)| n.as_str())
                    .collect(),
            ),
            missing(
                "x0",
                m.channels
                    .states
                    .iter()
                    .zip(&x0)
                    .filter(|(_, v)| v.is_none())
                    .map(|(n, _)| n.as_str())
                    .collect(),
            ),
        ]
        .into_iter()
        .flatten()
        .collect();
        if !all_missing.is_empty() {
            return Err(CliError::Usage(all_missing.join("; ")));
        }
        let fixed0 = |v: Option<Value>| v.unwrap_or(Value::Fixed(0.0));
        Ok(Plan {
            params: params.into_iter().map(fixed0).collect(),
            // entries of unmeasured states are unused (the state itself is read)
            theta: theta.into_iter().map(fixed0).collect(),
            uncertain,
            x0: x0.into_iter().map(fixed0).collect(),
            varied,
            model,
        })
    }

    /// The values and initial state of one run: ranges drawn from `rng`
    /// (their midpoints without one); also the drawn values, in
    /// [`Plan::varied`] order.
    pub fn sample(&self, mut rng: Option<&mut Rng>) -> (Values, Vec<f64>, Vec<f64>) {
        let mut drawn = Vec::new();
        let mut get = |v: Value| match (&mut rng, v) {
            (Some(r), Value::Range(..)) => {
                let x = v.draw(r);
                drawn.push(x);
                x
            }
            (None, Value::Range(..)) => {
                drawn.push(v.mid());
                v.mid()
            }
            (_, Value::Fixed(x)) => x,
        };
        // draw order: --set, --theta, --x0, --theta-hat (as `varied`)
        let params: Vec<f64> = self.params.iter().map(|&v| get(v)).collect();
        let theta: Vec<f64> = self.theta.iter().map(|&v| get(v)).collect();
        let nominal = self.model.nominal_uncertain(&params);
        let uncertain: Vec<f64> = self
            .uncertain
            .iter()
            .zip(nominal)
            .map(|(v, nom)| v.map_or(nom, &mut get))
            .collect();
        let x0: Vec<f64> = self.x0.iter().map(|&v| get(v)).collect();
        (
            Values {
                params,
                theta,
                uncertain,
            },
            x0,
            drawn,
        )
    }
}

/// Integration settings of a run.
#[derive(Debug, Clone, Copy)]
pub struct RunSpec {
    pub t_end: f64,
    pub method: MethodName,
    pub rtol: f64,
    /// Samples recorded (equally spaced, both ends included).
    pub samples: usize,
}

impl RunSpec {
    /// The settings in words, as a sweep table records them.
    pub fn words(&self) -> String {
        format!(
            "t_end={} rtol={:e} method={} samples={}",
            self.t_end,
            self.rtol,
            self.method.name(),
            self.samples
        )
    }
}

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MethodName {
    Dopri5,
    Tsit5,
    Rk4,
}

impl MethodName {
    /// The name `--method` takes.
    pub fn name(self) -> &'static str {
        match self {
            MethodName::Dopri5 => "dopri5",
            MethodName::Tsit5 => "tsit5",
            MethodName::Rk4 => "rk4",
        }
    }

    /// Parses `dopri5|tsit5|rk4`.
    pub fn parse(s: &str) -> Result<MethodName, CliError> {
        match s.to_ascii_lowercase().as_str() {
            "dopri5" => Ok(MethodName::Dopri5),
            "tsit5" => Ok(MethodName::Tsit5),
            "rk4" => Ok(MethodName::Rk4),
            _ => Err(CliError::Usage(format!(
                "--method: `{s}` is not a method; valid: dopri5, tsit5, rk4{}",
                did_you_mean(s, ["dopri5", "tsit5", "rk4"].into_iter())
            ))),
        }
    }
}

/// Absolute tolerance of the adaptive methods; step of `rk4` (s).
pub const ATOL: f64 = 1e-10;
pub const RK4_STEP: f64 = 1e-3;

/// Integrates one run and records every channel (`t`, then
/// [`iandi_interp::Channels::all`]) at `spec.samples` equally spaced times.
pub fn record(
    model: &Arc<Model>,
    values: &Values,
    x0: &[f64],
    spec: &RunSpec,
) -> Result<Recording, CliError> {
    let names: Vec<String> = std::iter::once("t".to_string())
        .chain(model.channels.all())
        .collect();
    let width = names.len();
    let mut rec = Recording::with_names(names);
    rec.reserve(spec.samples)
        .map_err(|e| CliError::Usage(format!("--samples: {e}")))?;
    let lp = Loop::new(model.clone(), values);
    let mut row = vec![0.0; width];
    let dt = spec.t_end / (spec.samples.max(2) - 1) as f64;
    let result = integrate(model.dim(), &lp, x0, spec, dt, &mut |t, x| {
        row[0] = t;
        lp.observe(t, x, &mut row[1..]);
        let _ = rec.push(&row);
    })?;
    result.map_err(|e| CliError::Simulation(format!("{}: {e}", model.name)))?;
    Ok(rec)
}

/// Runs `lp` from `x0` to `spec.t_end`, calling `observe` at the output
/// times; the outer error is an unsupported dimension, the inner one the
/// integrator's.
pub fn integrate(
    dim: usize,
    lp: &Loop,
    x0: &[f64],
    spec: &RunSpec,
    dt: f64,
    observe: &mut dyn FnMut(f64, &[f64]),
) -> Result<Result<(), iandi_runtime::SimError>, CliError> {
    fn go<const N: usize, M: Method>(
        lp: &Loop,
        x0: &[f64],
        t_end: f64,
        dt: f64,
        method: &M,
        observe: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<(), iandi_runtime::SimError> {
        let sys = Fixed::<N>(lp.clone());
        let x0: [f64; N] = State::from_slice(x0).unwrap_or([f64::NAN; N]);
        solve_dense(&sys, 0.0, x0, t_end, method, Output::Every(dt), |t, x| {
            observe(t, x)
        })
        .map(|_| ())
    }
    let r = with_dim!(dim, N => match spec.method {
        MethodName::Dopri5 => go::<N, _>(lp, x0, spec.t_end, dt, &Dopri5::new(spec.rtol, ATOL), observe),
        MethodName::Tsit5 => go::<N, _>(lp, x0, spec.t_end, dt, &Tsit5::new(spec.rtol, ATOL), observe),
        MethodName::Rk4 => go::<N, _>(lp, x0, spec.t_end, dt, &Rk4::new(RK4_STEP.min(spec.t_end)), observe),
    });
    r.ok_or_else(|| {
        CliError::Usage(format!(
            "the closed loop has {dim} states; the run-time loop supports at most {}",
            iandi_interp::MAX_DIM
        ))
    })
}
