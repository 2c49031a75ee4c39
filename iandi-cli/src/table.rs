//! Sweeps beyond one machine: `--shard K/N` slices of the run indices, the
//! per-run table written as Parquet (`--parquet`), and `iandi sweep merge`.
//!
//! The Parquet file has one row per run: `run` (INT64), one DOUBLE column per
//! drawn value and metric (null where the run failed), and `status` (UTF-8:
//! `ok`, or the error). Its key-value metadata names the design, the number of
//! runs, the seed, the values given on the command line and the shard, so
//! [`merge`] can check that the parts belong together and cover every index
//! once. The writer is deterministic (one row group, no compression, no
//! timestamps): merging the parts of a sharded sweep gives the very file the
//! unsharded sweep writes.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use iandi_designs::contract::{Shard, SweepOut};
use iandi_runtime::SweepReport;
use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::types::Type;

use crate::{shown, CliError};

/// clap value parser of `--shard K/N`: slice `K` (from 0) of `N`.
pub fn shard(s: &str) -> Result<Shard, String> {
    let bad = || {
        format!(
            "`{}` is not K/N (the K-th of N slices, K from 0 to N-1: e.g. 0/4)",
            crate::printable(s)
        )
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    Shard::new(k, n)
}

/// What a sweep's table belongs to (the Parquet file's key-value metadata).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Meta {
    /// The design or example (as given on the command line).
    pub design: String,
    /// Runs of the whole sweep.
    pub runs: usize,
    /// The seed.
    pub seed: u64,
    /// The values given (`--set …`), in words; parts must agree on them.
    pub values: String,
    /// Which slice this table holds.
    pub shard: Shard,
    /// How each run was integrated (`t_end=2 rtol=1e-8 method=dopri5
    /// samples=101`); parts must agree on it.
    pub settings: String,
    /// The iandi version that ran the sweep; parts must agree on it.
    pub version: String,
}

/// The version written into every table ([`Meta::version`]).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The per-run table of a sweep (or of one shard of it).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// What it belongs to.
    pub meta: Meta,
    /// Names of the value columns (drawn values, metrics).
    pub columns: Vec<String>,
    /// Run index of each row.
    pub runs: Vec<u64>,
    /// Per row, per column: the value (`None`: the run failed).
    pub rows: Vec<Vec<Option<f64>>>,
    /// Per row: `ok` or why the run failed.
    pub status: Vec<String>,
}

const KEYS: [&str; 7] = [
    "iandi.design",
    "iandi.runs",
    "iandi.seed",
    "iandi.values",
    "iandi.shard",
    "iandi.settings",
    "iandi.version",
];

fn pq(path: &Path, e: parquet::errors::ParquetError) -> CliError {
    CliError::Io(format!("{}: {e}", shown(path)))
}

impl Table {
    /// The table of a built-in example's sweep (or shard).
    pub fn of_sweep(meta: Meta, out: &SweepOut) -> Table {
        let failed = |k: usize| out.errors.get(k).and_then(Option::as_ref);
        Table {
            meta,
            columns: out.metrics.clone(),
            runs: out.runs.iter().map(|&i| i as u64).collect(),
            rows: (0..out.rows.len())
                .map(|k| match failed(k) {
                    Some(_) => vec![None; out.metrics.len()],
                    None => out.rows[k].iter().map(|&v| Some(v)).collect(),
                })
                .collect(),
            status: (0..out.rows.len())
                .map(|k| failed(k).cloned().unwrap_or_else(|| "ok".into()))
                .collect(),
        }
    }

    /// The table of the runtime's sweep report whose first run is `first`.
    pub fn of_report(meta: Meta, report: &SweepReport, first: usize) -> Table {
        Table {
            meta,
            columns: report.names.clone(),
            runs: (first..first + report.len()).map(|i| i as u64).collect(),
            rows: report
                .runs
                .iter()
                .map(|r| match r {
                    Ok(v) => v.iter().map(|&x| Some(x)).collect(),
                    Err(_) => vec![None; report.names.len()],
                })
                .collect(),
            status: report
                .runs
                .iter()
                .map(|r| match r {
                    Ok(_) => "ok".to_string(),
                    Err(e) => e.to_string(),
                })
                .collect(),
        }
    }

    /// The file's bytes.
    pub fn to_parquet(&self) -> Result<Vec<u8>, parquet::errors::ParquetError> {
        let mut fields = vec![Arc::new(
            Type::primitive_type_builder("run", Physical::INT64)
                .with_repetition(Repetition::REQUIRED)
                .build()?,
        )];
        for c in &self.columns {
            fields.push(Arc::new(
                Type::primitive_type_builder(c, Physical::DOUBLE)
                    .with_repetition(Repetition::OPTIONAL)
                    .build()?,
            ));
        }
        fields.push(Arc::new(
            Type::primitive_type_builder("status", Physical::BYTE_ARRAY)
                .with_repetition(Repetition::REQUIRED)
                .with_logical_type(Some(LogicalType::String))
                .build()?,
        ));
        let schema = Type::group_type_builder("sweep")
            .with_fields(fields)
            .build()?;
        let m = &self.meta;
        let values = [
            m.design.clone(),
            m.runs.to_string(),
            m.seed.to_string(),
            m.values.clone(),
            m.shard.to_string(),
            m.settings.clone(),
            m.version.clone(),
        ];
        let kv = KEYS
            .iter()
            .zip(values)
            .map(|(k, v)| KeyValue::new(k.to_string(), v))
            .collect();
        let props = WriterProperties::builder()
            .set_key_value_metadata(Some(kv))
            .build();
        let mut buf = Vec::new();
        let mut w = SerializedFileWriter::new(&mut buf, Arc::new(schema), Arc::new(props))?;
        let mut rg = w.next_row_group()?;
        let runs: Vec<i64> = self.runs.iter().map(|&r| r as i64).collect();
        let mut col = 0;
        while let Some(mut c) = rg.next_column()? {
            if col == 0 {
                c.typed::<Int64Type>().write_batch(&runs, None, None)?;
            } else if col <= self.columns.len() {
                let j = col - 1;
                let def: Vec<i16> = self
                    .rows
                    .iter()
                    .map(|r| i16::from(r[j].is_some()))
                    .collect();
                let vals: Vec<f64> = self.rows.iter().filter_map(|r| r[j]).collect();
                c.typed::<DoubleType>()
                    .write_batch(&vals, Some(&def), None)?;
            } else {
                let s: Vec<ByteArray> = self
                    .status
                    .iter()
                    .map(|s| ByteArray::from(s.as_str()))
                    .collect();
                c.typed::<ByteArrayType>().write_batch(&s, None, None)?;
            }
            c.close()?;
            col += 1;
        }
        rg.close()?;
        w.close()?;
        Ok(buf)
    }

    /// Writes the table to `path` atomically (parent directories created).
    pub fn write(&self, path: &Path) -> Result<(), CliError> {
        let bytes = self.to_parquet().map_err(|e| pq(path, e))?;
        iandi_runtime::write_atomic(path, |w| w.write_all(&bytes))
            .map_err(|e| CliError::Io(format!("{}: {e}", shown(path))))
    }

    /// Reads a table [`Table::write`] wrote.
    pub fn read(path: &Path) -> Result<Table, CliError> {
        let file = File::open(path).map_err(|e| CliError::Io(format!("{}: {e}", shown(path))))?;
        let r = SerializedFileReader::new(file).map_err(|e| pq(path, e))?;
        let not_ours = |why: &str| {
            CliError::Usage(format!(
                "{}: not a table of `iandi sweep --parquet` ({why})",
                shown(path)
            ))
        };
        let fm = r.metadata().file_metadata();
        let kv = fm.key_value_metadata().cloned().unwrap_or_default();
        let get = |k: &str| {
            kv.iter()
                .find(|e| e.key == k)
                .and_then(|e| e.value.clone())
                .ok_or_else(|| not_ours(&format!("no `{k}` metadata")))
        };
        let number = |k: &str| -> Result<u64, CliError> {
            get(k)?
                .parse()
                .map_err(|_| not_ours(&format!("`{k}` is not a number")))
        };
        let meta = Meta {
            design: get(KEYS[0])?,
            runs: number(KEYS[1])? as usize,
            seed: number(KEYS[2])?,
            values: get(KEYS[3])?,
            shard: shard(&get(KEYS[4])?).map_err(|e| not_ours(&e))?,
            settings: get(KEYS[5])?,
            version: get(KEYS[6])?,
        };
        let names: Vec<String> = fm
            .schema_descr()
            .columns()
            .iter()
            .map(|c| c.name().to_string())
            .collect();
        if names.len() < 2 || names[0] != "run" || names[names.len() - 1] != "status" {
            return Err(not_ours("its columns are not run, …, status"));
        }
        let columns = names[1..names.len() - 1].to_vec();
        let mut t = Table {
            meta,
            columns,
            runs: Vec::new(),
            rows: Vec::new(),
            status: Vec::new(),
        };
        for row in r.get_row_iter(None).map_err(|e| pq(path, e))? {
            let row = row.map_err(|e| pq(path, e))?;
            let mut vals = Vec::with_capacity(t.columns.len());
            for (k, (_, f)) in row.get_column_iter().enumerate() {
                match (k, f) {
                    (0, Field::Long(v)) => t.runs.push(*v as u64),
                    (_, Field::Double(v)) => vals.push(Some(*v)),
                    (_, Field::Null) => vals.push(None),
                    (_, Field::Str(s)) => t.status.push(s.clone()),
                    _ => return Err(not_ours("a column of an unexpected type")),
                }
            }
            t.rows.push(vals);
        }
        Ok(t)
    }
}

/// `iandi sweep merge`: the parts of one sharded sweep into the table of the
/// whole sweep. Every part must be of the same sweep (design, runs, seed,
/// values, columns, number of shards) and every shard given once: a missing
/// or a repeated shard is an error naming it.
pub fn merge(parts: &[PathBuf]) -> Result<Table, CliError> {
    if parts.is_empty() {
        return Err(CliError::Usage("sweep merge: no parts given".into()));
    }
    let mut tables = Vec::with_capacity(parts.len());
    for p in parts {
        tables.push((p, Table::read(p)?));
    }
    let (p0, first) = (tables[0].0, &tables[0].1);
    let n = first.meta.shard.count;
    let mut by_shard: Vec<Option<&Path>> = vec![None; n];
    for (p, t) in &tables {
        let m = &t.meta;
        let differs = |what: &str, a: &str, b: &str| {
            CliError::Usage(format!(
                "sweep merge: {} and {} are not parts of one sweep: {what} {a} vs {b}",
                shown(p0),
                shown(p),
            ))
        };
        let f = &first.meta;
        if m.design != f.design {
            return Err(differs("design", &f.design, &m.design));
        }
        if (m.runs, m.seed) != (f.runs, f.seed) {
            return Err(differs(
                "runs/seed",
                &format!("{}/{}", f.runs, f.seed),
                &format!("{}/{}", m.runs, m.seed),
            ));
        }
        if m.values != f.values {
            return Err(differs("values", &f.values, &m.values));
        }
        if m.settings != f.settings {
            return Err(differs("settings", &f.settings, &m.settings));
        }
        if m.version != f.version {
            return Err(differs("iandi version", &f.version, &m.version));
        }
        if t.columns != first.columns {
            return Err(differs(
                "columns",
                &first.columns.join(","),
                &t.columns.join(","),
            ));
        }
        if m.shard.count != n {
            return Err(differs(
                "number of shards",
                &n.to_string(),
                &m.shard.count.to_string(),
            ));
        }
        let want: Vec<u64> = m.shard.indices(m.runs).map(|i| i as u64).collect();
        if t.runs != want {
            return Err(CliError::Usage(format!(
                "sweep merge: {} (shard {}) does not hold that shard's runs {}..{}; rerun it",
                shown(p),
                m.shard,
                want.first().copied().unwrap_or(0),
                want.last().map_or(0, |l| l + 1)
            )));
        }
        let slot = &mut by_shard[m.shard.index];
        if let Some(other) = slot {
            return Err(CliError::Usage(format!(
                "sweep merge: shard {} is given twice: {} and {}",
                m.shard,
                shown(other),
                shown(p)
            )));
        }
        *slot = Some(p.as_path());
    }
    let missing: Vec<String> = by_shard
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(CliError::Usage(format!(
            "sweep merge: missing shard{} {} (rerun with --shard {} and merge again)",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", "),
            missing[0]
        )));
    }
    let mut out = Table {
        meta: Meta {
            shard: Shard::ALL,
            ..first.meta.clone()
        },
        columns: first.columns.clone(),
        runs: Vec::new(),
        rows: Vec::new(),
        status: Vec::new(),
    };
    tables.sort_by_key(|(_, t)| t.meta.shard.index);
    for (_, t) in tables {
        out.runs.extend(t.runs);
        out.rows.extend(t.rows);
        out.status.extend(t.status);
    }
    Ok(out)
}
