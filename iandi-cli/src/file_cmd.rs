//! The commands on a design file: `derive`, `simulate`, `sweep` (and their
//! `--watch`), with the flags they add to the built-in examples' commands.

use crate::derived::{self, Record};
use crate::file::SourceFile;
use crate::run::{self, Given, MethodName, Plan, RunSpec};
use crate::{CliError, DeriveFormat};
use iandi_interp::{Loop, Model};
use std::path::Path;

use crate::Stdout;
use std::sync::Arc;
use std::time::Instant;

/// `iandi derive FILE` flags.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct DeriveArgs {
    /// FILE only: the design to use when the file holds several (its `struct` name).
    #[arg(long = "design", id = "design_name", value_name = "NAME")]
    pub design: Option<String>,
    /// FILE only: re-derive whenever the file changes, printing what changed in the laws.
    #[arg(long)]
    pub watch: bool,
}

/// `iandi simulate|sweep FILE` flags.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RunArgs {
    /// FILE only: the design to use when the file holds several (its `struct` name).
    #[arg(long = "design", id = "design_name", value_name = "NAME")]
    pub design: Option<String>,
    /// True values of the unknowns (and uncertain constants), NAME=V,…
    /// (`theta[0]` or `theta_0`; sweeps: NAME=A..B). Built-in examples: the
    /// names their scenario takes (`iandi list`), default the paper's.
    #[arg(long, value_name = "NAME=V,…", allow_hyphen_values = true)]
    pub theta: Vec<String>,
    /// Initial states, NAME=V,… (sweeps: NAME=A..B).
    #[arg(long, value_name = "NAME=V,…", allow_hyphen_values = true)]
    pub x0: Vec<String>,
    /// Initial estimator states θ̂(0), NAME=V,… (default 0).
    #[arg(long, value_name = "NAME=V,…", allow_hyphen_values = true)]
    pub theta_hat: Vec<String>,
    /// Gains, known constants and nominals, NAME=V,… (default: the design's;
    /// sweeps: NAME=A..B).
    #[arg(long, value_name = "NAME=V,…", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// FILE only: a reference as an expression of t, NAME=EXPR (repeat the flag per
    /// reference; its derivatives are derived). Default 0.
    #[arg(long, value_name = "NAME=EXPR", allow_hyphen_values = true)]
    pub reference: Vec<String>,
    /// FILE only: integration method (dopri5, tsit5, rk4 with a 1 ms step).
    #[arg(long, value_name = "METHOD")]
    pub method: Option<String>,
    /// FILE only: recorded samples (equally spaced, both ends included).
    #[arg(long, value_name = "N", value_parser = crate::positive_usize)]
    pub samples: Option<usize>,
    /// FILE only: re-derive and re-run whenever the file changes.
    #[arg(long)]
    pub watch: bool,
}

/// `--t-end`, `--rtol` of `sweep FILE` (simulate has its own).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct SweepSpan {
    /// FILE only: final time in seconds (default 10).
    #[arg(long, value_parser = crate::positive_f64, allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// FILE only: relative tolerance (default 1e-8).
    #[arg(long, value_parser = crate::positive_f64, allow_hyphen_values = true)]
    pub rtol: Option<f64>,
}

/// Where a sweep's results go, and which slice of its runs it does.
#[derive(Debug, Clone, Copy)]
pub struct SweepTo<'a> {
    /// The slice of run indices (`--shard`).
    pub shard: iandi_designs::contract::Shard,
    /// `--csv`.
    pub csv: Option<&'a Path>,
    /// `--parquet`.
    pub parquet: Option<&'a Path>,
    /// Show a progress bar.
    pub progress: bool,
}

/// The values given on the command line, in words (the Parquet table's
/// `iandi.values`: the parts of one sweep must agree on them).
pub fn given_text(a: &RunArgs) -> String {
    let mut parts = Vec::new();
    for (flag, items) in [
        ("set", &a.set),
        ("theta", &a.theta),
        ("x0", &a.x0),
        ("theta-hat", &a.theta_hat),
        ("reference", &a.reference),
    ] {
        for i in items {
            parts.push(format!("--{flag} {i}"));
        }
    }
    if let Some(d) = &a.design {
        parts.push(format!("--design {d}"));
    }
    if let Some(m) = &a.method {
        parts.push(format!("--method {m}"));
    }
    if let Some(n) = a.samples {
        parts.push(format!("--samples {n}"));
    }
    parts.join(" ")
}

/// `report`'s CSV with the run column counting from `first` (a shard's
/// first run index); the CSV of the whole sweep for `first = 0`.
fn csv_from(report: &iandi_runtime::SweepReport, first: usize) -> String {
    let csv = report.to_csv_string();
    if first == 0 {
        return csv;
    }
    // Records start after a line break outside quotes; each with `{k},`.
    let mut out = String::with_capacity(csv.len() + 8 * report.len());
    let (mut quoted, mut at_start, mut header) = (false, false, true);
    let mut rest = csv.as_str();
    while let Some(c) = rest.chars().next() {
        if at_start && !header {
            let end = rest.find(',').unwrap_or(rest.len());
            let k: usize = rest[..end].parse().unwrap_or(0);
            out.push_str(&(first + k).to_string());
            rest = &rest[end..];
            at_start = false;
            continue;
        }
        match c {
            '"' => quoted = !quoted,
            '\n' if !quoted => {
                at_start = true;
                header = false;
            }
            _ => {}
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// `--design` or `--watch` given for a built-in example.
pub fn reject_derive_flags(a: &DeriveArgs) -> Result<(), CliError> {
    if a.design.is_some() || a.watch {
        return Err(CliError::Usage(
            "--design and --watch apply to a design file (iandi derive FILE ...), not to a built-in example".into(),
        ));
    }
    Ok(())
}

/// A design of a file, derived.
pub struct Loaded {
    pub file: SourceFile,
    pub design: iandi_design::ast::Design,
    pub derived: iandi_design::derive::Derived,
    pub name: String,
}

/// Reads `path` and derives the design `pick` (or the only one).
pub fn load(path: &Path, pick: Option<&str>) -> Result<Loaded, CliError> {
    let file = SourceFile::read(path)?;
    let block = file.pick(pick)?;
    let (design, derived) = file.derive(block, 1)?;
    let name = design
        .name
        .as_ref()
        .map(|(n, _)| n.clone())
        .unwrap_or_else(|| "Design".into());
    Ok(Loaded {
        file,
        design,
        derived,
        name,
    })
}

/// The derivation records of `path`: the design `pick`, or every design;
/// the laws' LaTeX only where `latex` (a text report or a `--watch` diff
/// reads the text alone, and printing LaTeX is a tenth of a large derivation).
pub fn records(path: &Path, pick: Option<&str>, latex: bool) -> Result<Vec<Record>, CliError> {
    let file = SourceFile::read(path)?;
    let blocks = match pick {
        Some(_) => vec![file.pick(pick)?],
        None => file.blocks()?,
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(4));
    let mut out = Vec::with_capacity(blocks.len());
    for b in blocks {
        let (design, derived) = file.derive(b, threads)?;
        let name = design
            .name
            .as_ref()
            .map(|(n, _)| n.clone())
            .unwrap_or_else(|| "Design".into());
        out.push(Record::new(&name, &derived, latex));
    }
    Ok(out)
}

/// `iandi derive FILE`: the report of the design `--design` (or of every design).
pub fn derive(
    out: &mut Stdout,
    path: &Path,
    a: &DeriveArgs,
    format: DeriveFormat,
) -> Result<(), CliError> {
    let show = |out: &mut Stdout, recs: &[Record]| {
        out.print(&derived::report(&path.display().to_string(), recs, format))
    };
    let latex = !matches!(format, DeriveFormat::Text);
    if !a.watch {
        return show(out, &records(path, a.design.as_deref(), latex)?);
    }
    let mut last: Option<Vec<Record>> = None;
    crate::watch::watch(path, &mut || {
        match records(path, a.design.as_deref(), latex) {
            Ok(recs) => {
                let r = match &last {
                    None => show(out, &recs),
                    Some(old) => print_changes(out, old, &recs),
                };
                last = Some(recs);
                if r.is_err() || out.closed() {
                    return false;
                }
            }
            Err(e) => eprintln!("iandi: {e}"),
        }
        true
    })
}

/// Prints what changed between two derivations of a file's designs.
fn print_changes(out: &mut Stdout, old: &[Record], new: &[Record]) -> Result<(), CliError> {
    let mut any = false;
    for n in new {
        match old.iter().find(|o| o.design == n.design) {
            Some(o) => {
                let d = derived::diff(o, n);
                if !d.is_empty() {
                    any = true;
                    out.line(&format!("# {} changed:", n.design))?;
                    for line in d {
                        out.line(&format!("  {line}"))?;
                    }
                }
            }
            None => {
                any = true;
                out.line(&format!("# {} added", n.design))?;
            }
        }
    }
    for o in old {
        if !new.iter().any(|n| n.design == o.design) {
            any = true;
            out.line(&format!("# {} removed", o.design))?;
        }
    }
    if !any {
        out.line("(the laws did not change)")?;
    }
    Ok(())
}

/// The run-time model of a loaded design, with `--reference`s.
pub fn model(l: &mut Loaded, refs: &[String]) -> Result<Arc<Model>, CliError> {
    let mut pairs = Vec::with_capacity(refs.len());
    for r in refs {
        let Some((name, expr)) = r.split_once('=') else {
            return Err(CliError::Usage(format!(
                "--reference: `{r}` is not NAME=EXPR (an expression of t, e.g. --reference yr=sin(t))"
            )));
        };
        pairs.push((run::element_name(name), expr.trim().to_string()));
    }
    Model::new(&l.design, &mut l.derived, &pairs)
        .map(Arc::new)
        .map_err(|e| CliError::Usage(format!("{}: {e}", l.name)))
}

fn spec(
    a: &RunArgs,
    t_end: Option<f64>,
    rtol: Option<f64>,
    samples: usize,
) -> Result<RunSpec, CliError> {
    Ok(RunSpec {
        t_end: t_end.unwrap_or(10.0),
        method: match &a.method {
            Some(m) => MethodName::parse(m)?,
            None => MethodName::Dopri5,
        },
        rtol: rtol.unwrap_or(1e-8),
        samples: a.samples.unwrap_or(samples),
    })
}

fn given(a: &RunArgs) -> Given {
    Given {
        theta: a.theta.clone(),
        x0: a.x0.clone(),
        theta_hat: a.theta_hat.clone(),
        set: a.set.clone(),
    }
}

/// `iandi simulate FILE`.
pub fn simulate(
    out: &mut Stdout,
    path: &Path,
    a: &RunArgs,
    t_end: Option<f64>,
    rtol: Option<f64>,
    csv: Option<&Path>,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    let once = |out: &mut Stdout| -> Result<(), CliError> {
        let mut l = load(path, a.design.as_deref())?;
        let m = model(&mut l, &a.reference)?;
        let plan = Plan::new(m.clone(), &given(a), false)?;
        let spec = spec(a, t_end, rtol, 1001)?;
        let (values, x0, _) = plan.sample(None);
        let start = Instant::now();
        let rec = run::record(&m, &values, &x0, &spec)?;
        let wall = start.elapsed();
        out.print(&crate::recording_summary(&rec))?;
        out.line(&format!(
            "simulated {} ({}) in {:.3} ms",
            l.name,
            path.display(),
            wall.as_secs_f64() * 1e3
        ))?;
        if let Some(p) = csv {
            crate::write_recording(&rec, p)?;
            out.line(&format!("wrote {}", p.display()))?;
        }
        if let Some(p) = plot {
            let title = format!("{} ({})", l.name, path.display());
            crate::plot_recording(&rec, &title, p)?;
            out.line(&format!("wrote {}", p.display()))?;
        }
        Ok(())
    };
    if !a.watch {
        return once(out);
    }
    let mut last: Option<Vec<Record>> = None;
    crate::watch::watch(path, &mut || {
        if let Ok(recs) = records(path, a.design.as_deref(), false) {
            if let Some(old) = &last {
                if print_changes(out, old, &recs).is_err() {
                    return false;
                }
            }
            last = Some(recs);
        }
        if let Err(e) = once(out) {
            eprintln!("iandi: {e}");
        }
        !out.closed()
    })
}

/// `iandi sweep FILE`: `runs` runs, values in ranges drawn per run
/// (`Rng::for_run(seed, i)`), in parallel; per run the drawn values, the final
/// states, the final |z| and the peak |u|.
pub fn sweep(
    out: &mut Stdout,
    path: &Path,
    a: &RunArgs,
    span: &SweepSpan,
    runs: usize,
    seed: u64,
    to: &SweepTo,
) -> Result<(), CliError> {
    let mut l = load(path, a.design.as_deref())?;
    let m = model(&mut l, &a.reference)?;
    let plan = Plan::new(m.clone(), &given(a), true)?;
    let spec = spec(a, span.t_end, span.rtol, 101)?;
    let mut names: Vec<String> = plan.varied.clone();
    names.extend(m.channels.states.iter().map(|s| format!("{s}_final")));
    names.push("z_norm_final".into());
    names.push("u_peak".into());
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    if m.dim() == 0 || m.dim() > iandi_interp::MAX_DIM {
        return Err(CliError::Usage(format!(
            "the closed loop has {} states; the run-time loop supports 1 to {}",
            m.dim(),
            iandi_interp::MAX_DIM
        )));
    }
    let ch = m.channels.clone();
    let (n, q, nu) = (m.n, m.q, ch.inputs.len());
    let start = Instant::now();
    let dt = spec.t_end / (spec.samples.max(2) - 1) as f64;
    let indices = to.shard.indices(runs);
    let first = indices.start;
    let report = iandi_designs::contract::run_indices(
        indices.clone(),
        seed,
        |_, rng| {
            let (values, x0, drawn) = plan.sample(Some(rng));
            let lp = Loop::new(m.clone(), &values);
            let mut row = vec![0.0; n + 3 * q + nu];
            let mut u_peak = 0.0_f64;
            let mut last = vec![0.0; row.len()];
            let r = run::integrate(m.dim(), &lp, &x0, &spec, dt, &mut |t, x| {
                lp.observe(t, x, &mut row);
                for v in &row[n + 3 * q..] {
                    u_peak = u_peak.max(v.abs());
                }
                last.copy_from_slice(&row);
            });
            match r {
                Ok(Ok(())) => {}
                Ok(Err(e)) => return Err(e),
                Err(e) => {
                    return Err(iandi_runtime::SimError::InvalidInput {
                        message: e.to_string(),
                    })
                }
            }
            let z: f64 = last[n + 2 * q..n + 3 * q]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt();
            let mut out = drawn;
            out.extend_from_slice(&last[..n]);
            out.push(z);
            out.push(u_peak);
            Ok(out)
        },
        &name_refs,
        to.progress,
    );
    let wall = start.elapsed().as_secs_f64();
    let done = report.len();
    out.line(&format!(
        "{} ({}): {runs} runs, seed {seed}",
        l.name,
        path.display()
    ))?;
    if to.shard != iandi_designs::contract::Shard::ALL {
        out.line(&format!(
            "shard {}: runs {}..{}",
            to.shard, indices.start, indices.end
        ))?;
    }
    out.print(&report.summary_table())?;
    let failed = done - report.n_ok();
    if failed > 0 {
        out.line(&format!("{failed} run(s) failed"))?;
        if let Some((i, e)) = report.failures().next() {
            out.line(&format!("first failure: run {}: {e}", first + i))?;
        }
    }
    out.line(&format!(
        "{done} runs in {wall:.3} s ({:.0} runs/s on {} threads)",
        done as f64 / wall,
        rayon::current_num_threads()
    ))?;
    if let Some(p) = to.csv {
        crate::write_text(p, &csv_from(&report, first))?;
        out.line(&format!("wrote {}", p.display()))?;
    }
    if let Some(p) = to.parquet {
        let meta = crate::table::Meta {
            design: path.display().to_string(),
            runs,
            seed,
            values: given_text(a),
            shard: to.shard,
            settings: spec.words(),
            version: crate::table::VERSION.to_string(),
        };
        crate::table::Table::of_report(meta, &report, first).write(p)?;
        out.line(&format!("wrote {}", p.display()))?;
    }
    Ok(())
}
