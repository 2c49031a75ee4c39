//! The `iandi` command line: list, derive, simulate, sweep and reproduce the
//! paper's examples.
//!
//! Exit codes: 0 success, 2 usage error (unknown design/scenario, bad number,
//! a number outside its range, a run longer than a recording holds),
//! 3 simulation failure (a diverging or invalid run), 4 I/O or other failure
//! (a file or standard output could not be written), 5 claims not reproduced
//! under `reproduce --strict`. A closed standard output (`iandi … | head`) is
//! not an error: the output stops and the command finishes with its own code.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use iandi_cli as cli;

mod export;

/// mimalloc: the derivation (`iandi derive FILE`) allocates many small node and
/// factor lists, where it is faster than the system allocator.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "iandi",
    version,
    about = "Adaptive control by Immersion and Invariance: derive, simulate, sweep and reproduce the paper's examples"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the designs (examples) and their scenarios.
    List,
    /// Print the derivation of a design: β, ∂β/∂x, w, ż, ζ, u.
    Derive {
        /// Example name (see `iandi list`).
        design: String,
        /// Print LaTeX instead of plain text.
        #[arg(long, conflicts_with = "json")]
        latex: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        file: cli::file_cmd::DeriveArgs,
    },
    /// Simulate one scenario of an example.
    Simulate {
        /// Example name (see `iandi list`).
        design: String,
        /// Scenario name (default: the example's first).
        #[arg(long)]
        scenario: Option<String>,
        /// Final time in seconds.
        #[arg(long, value_parser = cli::positive_f64, allow_hyphen_values = true)]
        t_end: Option<f64>,
        /// Relative tolerance of the adaptive integrator, in [1e-14, 0.1].
        #[arg(long, value_parser = cli::rtol, allow_hyphen_values = true)]
        rtol: Option<f64>,
        /// Write the recording as CSV (parent directories are created).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write a figure of every channel (PNG or SVG by extension).
        #[arg(long)]
        plot: Option<PathBuf>,
        #[command(flatten)]
        file: cli::file_cmd::RunArgs,
    },
    /// Monte-Carlo sweep of an example, in parallel.
    Sweep {
        /// Example name (see `iandi list`).
        design: String,
        /// Number of runs (at most 1000000).
        #[arg(long, value_parser = cli::runs, allow_hyphen_values = true)]
        runs: usize,
        /// Seed of the deterministic random draws.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Write per-run results as CSV (parent directories are created).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write per-run results as Parquet: run, drawn values, metrics, status
        /// (parent directories are created).
        #[arg(long, value_name = "PATH")]
        parquet: Option<PathBuf>,
        /// Run only slice K of N of the run indices (K from 0 to N-1, e.g. 0/4);
        /// run `i` is seeded by (seed, i), so its result does not depend on N.
        /// Merge the parts with `iandi sweep merge PARTS... -o OUT`.
        #[arg(long, value_name = "K/N", value_parser = cli::table::shard)]
        shard: Option<iandi_designs::contract::Shard>,
        /// Hide the progress bar.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        file: cli::file_cmd::RunArgs,
        #[command(flatten)]
        span: cli::file_cmd::SweepSpan,
    },
    /// Reproduce every paper example: figures and a Markdown summary of claims.
    Reproduce {
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Only these examples (default: all).
        #[arg(long)]
        only: Vec<String>,
        /// Exit with code 5 when any claim is not reproduced (default: report it and exit 0;
        /// a failed example is exit code 3 either way).
        #[arg(long)]
        strict: bool,
    },
    /// Export a design's controller: C99, an FMI 2.0 FMU or no_std Rust.
    Export(export::ExportArgs),
}

/// `iandi sweep merge PARTS... -o OUT`: the Parquet parts of a sharded sweep
/// into the table of the whole sweep (the same file the unsharded sweep writes).
#[derive(Parser)]
#[command(name = "iandi sweep merge")]
struct Merge {
    /// The parts (`iandi sweep ... --shard K/N --parquet PART`), every shard once.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The merged table.
    #[arg(short = 'o', long = "out", value_name = "PATH")]
    out: PathBuf,
}

fn main() -> ExitCode {
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if argv.len() > 2 && argv[1] == "sweep" && argv[2] == "merge" {
        return merge(&argv[3..]);
    }
    let args = match Cli::try_parse() {
        Ok(args) => args,
        Err(e) if e.use_stderr() => {
            // clap echoes the offending argument: print it with control characters escaped.
            report_raw(&e.render().to_string());
            return ExitCode::from(2);
        }
        Err(e) => return help(&e), // --help, --version
    };
    // A file-size limit (`ulimit -f`) makes a write fail with an error instead
    // of killing the process, so the atomic writes clean up their temporary files.
    #[cfg(unix)]
    let _ = signal_hook::flag::register(
        signal_hook::consts::SIGXFSZ,
        std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
    );
    let mut out = cli::Stdout::new();
    let result = match args.command {
        Command::List => out.print(&cli::list_text()),
        Command::Derive {
            design,
            latex,
            json,
            file,
        } => {
            let format = if json {
                cli::DeriveFormat::Json
            } else if latex {
                cli::DeriveFormat::Latex
            } else {
                cli::DeriveFormat::Text
            };
            if cli::file::is_file(&design) {
                cli::file_cmd::derive(&mut out, Path::new(&design), &file, format)
            } else {
                cli::file_cmd::reject_derive_flags(&file)
                    .and_then(|()| cli::find(&design))
                    .and_then(|ex| out.print(&cli::derive_text(ex, format)))
            }
        }
        Command::Simulate {
            design,
            scenario: _,
            t_end,
            rtol,
            csv,
            plot,
            file,
        } if cli::file::is_file(&design) => {
            let (csv, plot) = (csv.as_deref(), plot.as_deref());
            cli::file_cmd::simulate(&mut out, Path::new(&design), &file, t_end, rtol, csv, plot)
        }
        Command::Simulate {
            design,
            scenario,
            t_end,
            rtol,
            csv,
            plot,
            file,
        } => cli::builtin::reject_file_only(&file).and_then(|()| {
            simulate(
                &mut out,
                &design,
                scenario.as_deref(),
                t_end,
                rtol,
                csv,
                plot,
                &file,
            )
        }),
        Command::Sweep {
            design,
            runs,
            seed,
            csv,
            parquet,
            shard,
            quiet,
            file,
            span,
        } => {
            let to = cli::file_cmd::SweepTo {
                shard: shard.unwrap_or(iandi_designs::contract::Shard::ALL),
                csv: csv.as_deref(),
                parquet: parquet.as_deref(),
                progress: !quiet,
            };
            if cli::file::is_file(&design) {
                let p = Path::new(&design);
                cli::file_cmd::sweep(&mut out, p, &file, &span, runs, seed, &to)
            } else {
                cli::builtin::reject_file_only(&file)
                    .and_then(|()| cli::builtin::reject_file_span(&span))
                    .and_then(|()| sweep(&mut out, &design, runs, seed, &file, &to))
            }
        }
        Command::Reproduce {
            out: dir,
            only,
            strict,
        } => reproduce(&mut out, &dir, &only, strict),
        Command::Export(a) => export::run(&mut out, a),
    };
    match result.and_then(|()| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = out.flush();
            report(&e.to_string());
            ExitCode::from(e.exit_code())
        }
    }
}

/// `--help` and `--version`: clap's text on standard output (styled on a
/// terminal), exit 0 — or exit 4 when it cannot be written (`> /dev/full`).
fn help(e: &clap::Error) -> ExitCode {
    use std::io::IsTerminal as _;
    let text = e.render();
    let text = if std::io::stdout().is_terminal() {
        text.ansi().to_string()
    } else {
        text.to_string()
    };
    let mut out = cli::Stdout::new();
    match out.print(&text).and_then(|()| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            report(&e.to_string());
            ExitCode::from(e.exit_code())
        }
    }
}

/// `iandi: message` on standard error, control characters escaped; a
/// standard error that cannot be written is ignored (nothing else can be done).
fn report(message: &str) {
    report_raw(&format!("iandi: {message}\n"));
}

/// `text` on standard error, control characters but line breaks escaped.
fn report_raw(text: &str) {
    use std::io::Write as _;
    let lines: Vec<_> = text.split('\n').map(cli::printable).collect();
    let _ = std::io::stderr().write_all(lines.join("\n").as_bytes());
}

#[allow(clippy::too_many_arguments)]
fn simulate(
    out: &mut cli::Stdout,
    design: &str,
    scenario: Option<&str>,
    t_end: Option<f64>,
    rtol: Option<f64>,
    csv: Option<PathBuf>,
    plot: Option<PathBuf>,
    given: &cli::file_cmd::RunArgs,
) -> Result<(), cli::CliError> {
    let ex = cli::find(design)?;
    let sc = cli::find_scenario(ex, scenario)?;
    let scenario = sc.name;
    let what = format!("`{} --scenario {scenario}`", ex.name());
    let values = cli::builtin::values(sc.params(), given, &what)?;
    let opts = iandi_designs::RunOptions { t_end, rtol };
    let start = Instant::now();
    let rec = sc
        .simulate_with(&opts, &values)
        .map_err(|e| cli::CliError::simulation(&format!("{} / {scenario}", ex.name()), &e))?;
    let wall = start.elapsed();
    out.print(&cli::recording_summary(&rec))?;
    out.line(&format!(
        "simulated {} / {scenario} in {:.3} ms",
        ex.name(),
        wall.as_secs_f64() * 1e3
    ))?;
    if let Some(note) = cli::end_note(&rec, opts.resolve(sc.defaults).t_end) {
        out.line(&note)?;
    }
    if let Some(path) = csv {
        cli::write_recording(&rec, &path)?;
        out.line(&format!("wrote {}", cli::shown(&path)))?;
    }
    if let Some(path) = plot {
        cli::plot_recording(&rec, &format!("{} / {scenario}", ex.title()), &path)?;
        out.line(&format!("wrote {}", cli::shown(&path)))?;
    }
    Ok(())
}

fn sweep(
    out: &mut cli::Stdout,
    design: &str,
    runs: usize,
    seed: u64,
    given: &cli::file_cmd::RunArgs,
    to: &cli::file_cmd::SweepTo,
) -> Result<(), cli::CliError> {
    let ex = cli::find(design)?;
    let Some(sw) = ex.sweep() else {
        return Err(cli::CliError::Usage(format!(
            "example `{}` has no sweep; examples with sweeps: {}",
            ex.name(),
            cli::names_with_sweep().join(", ")
        )));
    };
    let what = format!("the sweep of `{}`", ex.name());
    let part = iandi_designs::contract::SweepPart {
        shard: to.shard,
        values: cli::builtin::per_run(&sw.params(), given, &what)?,
    };
    let start = Instant::now();
    let opts = iandi_designs::contract::SweepOptions {
        runs,
        seed,
        progress: to.progress,
    };
    let result = sw
        .run_part(&opts, &part)
        .map_err(|e| cli::CliError::simulation(ex.name(), &e))?;
    let wall = start.elapsed().as_secs_f64();
    let done = result.rows.len();
    out.print(&cli::sweep_summary(&result))?;
    if to.shard != iandi_designs::contract::Shard::ALL {
        let r = to.shard.indices(runs);
        out.line(&format!(
            "shard {} of the {runs} runs: runs {}..{}",
            to.shard, r.start, r.end
        ))?;
    }
    out.line(&format!(
        "{done} runs in {:.3} s ({:.0} runs/s on {} threads)",
        wall,
        done as f64 / wall,
        rayon::current_num_threads()
    ))?;
    if let Some(path) = to.csv {
        cli::write_text(path, &cli::sweep_csv(&result))?;
        out.line(&format!("wrote {}", cli::shown(path)))?;
    }
    if let Some(path) = to.parquet {
        let meta = cli::table::Meta {
            design: ex.name().to_string(),
            runs,
            seed,
            values: cli::file_cmd::given_text(given),
            shard: to.shard,
            settings: "the example's own".to_string(),
            version: cli::table::VERSION.to_string(),
        };
        cli::table::Table::of_sweep(meta, &result).write(path)?;
        out.line(&format!("wrote {}", cli::shown(path)))?;
    }
    Ok(())
}

fn merge(args: &[std::ffi::OsString]) -> ExitCode {
    let name = std::ffi::OsString::from("iandi sweep merge");
    let m = match Merge::try_parse_from(std::iter::once(&name).chain(args)) {
        Ok(m) => m,
        Err(e) if e.use_stderr() => {
            report_raw(&e.render().to_string());
            return ExitCode::from(2);
        }
        Err(e) => return help(&e),
    };
    let mut out = cli::Stdout::new();
    let r = cli::table::merge(&m.parts).and_then(|t| {
        t.write(&m.out)?;
        out.line(&format!(
            "merged {} parts: {} runs of `{}` (seed {}); wrote {}",
            m.parts.len(),
            t.runs.len(),
            cli::printable(&t.meta.design),
            t.meta.seed,
            cli::shown(&m.out)
        ))
    });
    match r.and_then(|()| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = out.flush();
            report(&e.to_string());
            ExitCode::from(e.exit_code())
        }
    }
}

fn reproduce(
    stdout: &mut cli::Stdout,
    out: &Path,
    only: &[String],
    strict: bool,
) -> Result<(), cli::CliError> {
    let report = cli::reproduce_all(out, only, true)?;
    stdout.line(&cli::shown(&report.summary_path))?;
    if report.failed_claims > 0 || !report.errors.is_empty() {
        stdout.flush()?;
        self::report(&format!(
            "{} claim(s) not reproduced, {} example(s) failed; see {}",
            report.failed_claims,
            report.errors.len(),
            cli::shown(&report.summary_path)
        ));
    }
    if !report.errors.is_empty() {
        // A file that could not be written is exit code 4, before a failed simulation's 3.
        let messages: Vec<&str> = report.errors.iter().map(|e| e.message()).collect();
        let message = messages.join("; ");
        return Err(
            if report
                .errors
                .iter()
                .any(|e| matches!(e, cli::CliError::Io(_)))
            {
                cli::CliError::Io(message)
            } else {
                cli::CliError::Simulation(message)
            },
        );
    }
    if strict && report.failed_claims > 0 {
        return Err(cli::CliError::ClaimsNotReproduced(format!(
            "{} (--strict); see {}",
            report.failed_claims,
            cli::shown(&report.summary_path)
        )));
    }
    Ok(())
}
