//! Exports an I&I design's controller out of Rust: C99 source (`<math.h>`
//! only, `double` or `float`), FMI 2.0 co-simulation FMUs (the controller
//! alone, or the design's closed loop) and a `#![no_std]` Rust module with
//! `libm` math (an export of the same laws, not the `design!` expansion).
//!
//! The derivation runs at run time ([`iandi_design::derive_text`]) on a
//! `design!` block's body; the laws are the optimised programs of
//! `iandi-expr`'s code IR, the same ones the macro lowers to Rust, printed by
//! `iandi_expr::emit::c`. See `docs/export.md`.
//!
//! ```no_run
//! use iandi_export::{load, c_export, write_files, Precision};
//! let model = load(&iandi_export::builtin("boost")?)?;
//! let c = c_export(&model, Precision::F64)?;
//! write_files(std::path::Path::new("out/boost-c"), &c.files())?;
//! # Ok::<(), iandi_export::ExportError>(())
//! ```
#![forbid(unsafe_code)]

pub mod c;
pub mod fmu;
pub mod model;
pub mod nostd;
pub mod precision;
pub mod source;
pub mod write;

pub use c::CFiles;
pub use iandi_expr::emit::c::Precision;
pub use model::Model;
pub use source::{blocks, builtin, builtin_names, select};
pub use write::{write_file, write_files};

use std::path::PathBuf;

/// Everything an export can fail with.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("unknown design `{name}`; built-in designs: {valid}")]
    UnknownDesign { name: String, valid: String },
    #[error("{origin}: no design! block {name}{}", if found.is_empty() { String::new() } else { format!(" (found: {found})") })]
    NoSuchBlock {
        origin: String,
        name: String,
        found: String,
    },
    #[error("{origin} holds several design! blocks ({found}): name one as FILE:Struct")]
    SeveralBlocks { origin: String, found: String },
    #[error("the design does not derive:\n{}", .0.join("\n"))]
    Design(Vec<String>),
    #[error("cannot print the laws: {0}")]
    Print(String),
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Compiler(String),
}

/// The design of a block body, derived: its [`Model`].
pub fn load(body: &str) -> Result<Model, ExportError> {
    let (design, derived) = iandi_design::derive_text(body)
        .map_err(|es| ExportError::Design(es.iter().map(|e| e.to_string()).collect()))?;
    let name = design
        .name
        .as_ref()
        .map(|(n, _)| n.clone())
        .unwrap_or_else(|| "Design".to_string());
    Ok(Model::new(&name, &derived))
}

/// A C export: the files, and for `float` the measured deviation.
pub struct CExport {
    pub files: CFiles,
    pub deviation: Option<precision::Deviation>,
}

impl CExport {
    /// `(file name, contents)` of the header and the source.
    pub fn files(&self) -> Vec<(String, String)> {
        vec![
            (self.files.header_name.clone(), self.files.header.clone()),
            (self.files.source_name.clone(), self.files.source.clone()),
        ]
    }
}

/// The C99 header and source of `model`; in `float`, the deviation from the
/// `double` controller is measured ([`precision::deviation`]) and written
/// into the header.
pub fn c_export(model: &Model, precision: Precision) -> Result<CExport, ExportError> {
    let deviation = (precision == Precision::F32).then(|| precision::deviation(model));
    let note = deviation
        .as_ref()
        .map(|d| d.lines(model))
        .unwrap_or_default();
    let files = c::c_files(model, precision, &note)?;
    Ok(CExport { files, deviation })
}

/// Which inputs of an FMU carry the design's references (empty without any).
pub fn reference_inputs(model: &Model) -> Vec<String> {
    model.refs.clone()
}

/// The default closed-loop substep and experiment end of a design: the
/// documented scenario's step and span ([`precision::scenario`]) where there
/// is one, else 1e-3 s and 10 s.
pub fn fmu_defaults(model: &Model) -> (f64, f64) {
    precision::scenario(&model.name).map_or((1e-3, 10.0), |s| (s.dt, s.t_end))
}

/// The FMU sources of `model` (`kind`), in `precision`, with the closed
/// loop's default substep `substep` (None: [`fmu_defaults`]).
pub fn fmu_export(
    model: &Model,
    kind: fmu::Kind,
    precision: Precision,
    substep: Option<f64>,
) -> Result<fmu::FmuSources, ExportError> {
    let c = c_export(model, precision)?;
    let (dt, stop) = fmu_defaults(model);
    Ok(fmu::sources(
        model,
        c.files,
        kind,
        substep.unwrap_or(dt),
        stop,
    ))
}
