//! `iandi export`: the controller out of Rust (C99, an FMI 2.0 FMU, no_std
//! Rust), through the `iandi-export` library.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use iandi_cli::{CliError, Stdout};
use iandi_export::fmu::{write_fmu, Kind};
use iandi_export::{
    blocks, builtin, builtin_names, c_export, fmu_export, load, select, write_files, ExportError,
    Model, Precision,
};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ModelArg {
    /// The controller: inputs y and the references, outputs u and the estimates.
    Controller,
    /// The design's plant model with the controller.
    ClosedLoop,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum PrecisionArg {
    F64,
    F32,
}

/// `iandi export DESIGN-or-FILE --c DIR | --fmu PATH.fmu | --rust-no-std DIR`.
#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("target").required(true).args(["c", "fmu", "rust_no_std"])))]
pub struct ExportArgs {
    /// A built-in design (`boost`, `wing-rock`, `flight-attitude`, ...), a file
    /// holding one `design!` block, or FILE:Struct to pick one of several.
    pub design: String,
    /// Write NAME.h and NAME.c (C99, <math.h> only) into DIR.
    #[arg(long, value_name = "DIR")]
    pub c: Option<PathBuf>,
    /// Write an FMI 2.0 co-simulation FMU (compiled here by --cc).
    #[arg(long, value_name = "PATH.fmu")]
    pub fmu: Option<PathBuf>,
    /// Write NAME.rs, a no_std Rust module with libm math, into DIR.
    #[arg(long, value_name = "DIR")]
    pub rust_no_std: Option<PathBuf>,
    /// What the FMU holds.
    #[arg(long, value_enum, default_value = "controller")]
    pub model: ModelArg,
    /// Floating-point type of the exported code.
    #[arg(long, value_enum, default_value = "f64")]
    pub precision: PrecisionArg,
    /// Longest RK4 substep of the closed-loop FMU (s; default: the design's scenario step, else 1e-3).
    #[arg(long, value_parser = iandi_cli::positive_f64)]
    pub substep: Option<f64>,
    /// The C compiler that builds the FMU's binary.
    #[arg(long, default_value = "gcc")]
    pub cc: String,
}

fn err(e: ExportError) -> CliError {
    match e {
        ExportError::Io { .. } | ExportError::Compiler(_) => CliError::Io(e.to_string()),
        _ => CliError::Usage(e.to_string()),
    }
}

/// The block body named by the command line's DESIGN.
fn design_text(arg: &str) -> Result<String, CliError> {
    let file_and_struct = arg.rsplit_once(':').filter(|(f, _)| Path::new(f).is_file());
    if Path::new(arg).is_file() {
        let src = iandi_cli::file::read_text(Path::new(arg))
            .map_err(|e| CliError::Io(format!("cannot read {arg}: {e}")))?;
        return select(&blocks(&src).map_err(err)?, None, arg).map_err(err);
    }
    if let Some((file, ty)) = file_and_struct {
        let src = iandi_cli::file::read_text(Path::new(file))
            .map_err(|e| CliError::Io(format!("cannot read {file}: {e}")))?;
        return select(&blocks(&src).map_err(err)?, Some(ty), file).map_err(err);
    }
    builtin(arg).map_err(|_| {
        CliError::Usage(format!(
            "`{arg}` is neither a file nor a built-in design; built-in designs: {}",
            builtin_names().join(", ")
        ))
    })
}

fn references_note(m: &Model) {
    if !m.refs.is_empty() {
        eprintln!(
            "note: the design's references ({}) are inputs of the same names ({}); the FMU holds each between communication points",
            m.refs.join(", "),
            m.refs.iter().map(|r| format!("`{r}`")).collect::<Vec<_>>().join(", ")
        );
    }
}

/// Runs `iandi export`.
pub fn run(out: &mut Stdout, a: ExportArgs) -> Result<(), CliError> {
    let model = load(&design_text(&a.design)?).map_err(err)?;
    let precision = match a.precision {
        PrecisionArg::F64 => Precision::F64,
        PrecisionArg::F32 => Precision::F32,
    };
    if let Some(dir) = &a.c {
        let c = c_export(&model, precision).map_err(err)?;
        write_files(dir, &c.files()).map_err(err)?;
        out.line(&format!(
            "wrote {} and {} into {}",
            c.files.header_name,
            c.files.source_name,
            dir.display()
        ))?;
        if let Some(d) = &c.deviation {
            for l in d.lines(&model) {
                out.line(&l)?;
            }
        }
    }
    if let Some(path) = &a.fmu {
        let kind = match a.model {
            ModelArg::Controller => Kind::Controller,
            ModelArg::ClosedLoop => Kind::ClosedLoop,
        };
        let s = fmu_export(&model, kind, precision, a.substep).map_err(err)?;
        write_fmu(path, &s, &a.cc).map_err(err)?;
        out.line(&format!(
            "wrote {} (FMI 2.0 co-simulation, model identifier {})",
            path.display(),
            s.model_identifier
        ))?;
        references_note(&model);
    }
    if let Some(dir) = &a.rust_no_std {
        let text = iandi_export::nostd::module(&model, precision).map_err(err)?;
        let name = format!("{}.rs", model.prefix);
        write_files(dir, &[(name.clone(), text)]).map_err(err)?;
        out.line(&format!(
            "wrote {name} (no_std Rust, libm math) into {}",
            dir.display()
        ))?;
    }
    Ok(())
}
