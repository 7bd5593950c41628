//! The files of a dispersion study, written into a staging directory and
//! committed together ([`crate::output::atomic::AtomicOutputs`]):
//!
//! | file | content |
//! | --- | --- |
//! | `dispersion.csv` | one row per run: `index`, `block` (Saltelli only: A, B, AB1, …), each input (scenario units, named as in the spec), `units`, every metric of [`super::table_metrics`] (SI), the impact points ([`IMPACT_COLUMNS`], m), `error` |
//! | `dispersion.parquet` | the same columns (Parquet 2, uncompressed, one row group per [`ROW_GROUP`] runs: `index` INT64, inputs and metrics DOUBLE (optional), `block`, `units` and `error` UTF-8 strings) |
//! | `statistics.csv` | `metric, statistic, value, ci_low, ci_high, n`: mean, std, p1 … p99, and `P(>strength)` |
//! | `sensitivity.csv` | `metric, input, spearman, first_order, first_order_ci_low, first_order_ci_high, total, total_ci_low, total_ci_high` |
//! | `statistics.json` | the [`super::Report`] |
//!
//! Rows are written as their chunk finishes; Parquet row groups are
//! flushed every [`ROW_GROUP`] rows, so neither writer holds more than a
//! row group in memory.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use super::{table_metrics, Collector, Method, Report, RunRow, Study};
use crate::control::Control;
use crate::error::AppError;
use crate::output::atomic::AtomicOutputs;
use crate::sweep::{csv_number, metric_values, METRIC_COLUMNS, UNITS_COLUMN};

/// The run table (CSV).
pub const CSV_FILE: &str = "dispersion.csv";
/// The run table (Parquet).
pub const PARQUET_FILE: &str = "dispersion.parquet";
/// The statistics table.
pub const STATISTICS_FILE: &str = "statistics.csv";
/// The sensitivity table.
pub const SENSITIVITY_FILE: &str = "sensitivity.csv";
/// The report.
pub const REPORT_FILE: &str = "statistics.json";

/// Runs per Parquet row group.
pub const ROW_GROUP: usize = 8192;

/// The impact-point columns (after the metrics): horizontal position of
/// each body's ground impact from the release point, m (empty for a body
/// still in the air at the end).
pub const IMPACT_COLUMNS: [&str; 4] = [
    "lead_impact_x_m",
    "lead_impact_y_m",
    "follower_impact_x_m",
    "follower_impact_y_m",
];

/// The impact columns of a row.
fn row_impacts(row: &RunRow) -> [Option<f64>; 4] {
    let [l, f] = row.impacts;
    [
        l.map(|p| p[0]),
        l.map(|p| p[1]),
        f.map(|p| p[0]),
        f.map(|p| p[1]),
    ]
}

/// The name of Saltelli block `b` of `d` inputs: A, B, AB1 … ABd.
pub fn block_name(b: usize) -> String {
    match b {
        0 => "A".into(),
        1 => "B".into(),
        k => format!("AB{}", k - 1),
    }
}

/// The header of the run tables.
pub fn header(study: &Study) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    if study.spec().method == Method::Saltelli {
        h.push("block".into());
    }
    h.extend(study.input_names());
    h.push(UNITS_COLUMN.into());
    h.extend(table_metrics().iter().map(|s| s.to_string()));
    h.extend(IMPACT_COLUMNS.iter().map(|s| s.to_string()));
    h.push("error".into());
    h
}

/// The metric values of a row aligned with [`table_metrics`].
fn row_metrics(row: &RunRow) -> Vec<Option<f64>> {
    let keep: Vec<usize> = table_metrics()
        .iter()
        .map(|m| {
            METRIC_COLUMNS
                .iter()
                .position(|c| c == m)
                .expect("a metric")
        })
        .collect();
    match &row.result {
        Ok(s) => {
            let v = metric_values(s);
            keep.iter().map(|i| v[*i]).collect()
        }
        Err(_) => vec![None; keep.len()],
    }
}

/// One CSV record of a row.
pub fn record(study: &Study, row: &RunRow) -> Vec<String> {
    let mut r = vec![row.index.to_string()];
    if study.spec().method == Method::Saltelli {
        r.push(block_name(row.block));
    }
    r.extend(row.inputs.iter().map(|x| csv_number(Some(*x))));
    r.push(study.base().units().as_str().to_string());
    r.extend(row_metrics(row).into_iter().map(csv_number));
    r.extend(row_impacts(row).into_iter().map(csv_number));
    r.push(match &row.result {
        Ok(_) => String::new(),
        Err(e) => e.clone(),
    });
    r
}

/// Writes the run table as Parquet, a row group at a time.
pub struct ParquetSink {
    w: SerializedFileWriter<BufWriter<File>>,
    saltelli: bool,
    units: String,
    d: usize,
    // Buffered columns of the current row group.
    index: Vec<i64>,
    block: Vec<ByteArray>,
    inputs: Vec<Vec<f64>>,
    metrics: Vec<Vec<Option<f64>>>,
    error: Vec<Option<String>>,
}

fn column(name: &str, t: PhysicalType, rep: Repetition, string: bool) -> Arc<Type> {
    let mut b = Type::primitive_type_builder(name, t).with_repetition(rep);
    if string {
        b = b.with_logical_type(Some(LogicalType::String));
    }
    Arc::new(b.build().expect("a valid column type"))
}

impl ParquetSink {
    /// A sink for `study`'s rows into `file`.
    pub fn new(file: File, study: &Study) -> Result<ParquetSink, parquet::errors::ParquetError> {
        let saltelli = study.spec().method == Method::Saltelli;
        let mut fields = vec![column(
            "index",
            PhysicalType::INT64,
            Repetition::REQUIRED,
            false,
        )];
        if saltelli {
            fields.push(column(
                "block",
                PhysicalType::BYTE_ARRAY,
                Repetition::REQUIRED,
                true,
            ));
        }
        for n in study.input_names() {
            fields.push(column(
                &n,
                PhysicalType::DOUBLE,
                Repetition::REQUIRED,
                false,
            ));
        }
        fields.push(column(
            UNITS_COLUMN,
            PhysicalType::BYTE_ARRAY,
            Repetition::REQUIRED,
            true,
        ));
        for m in table_metrics().into_iter().chain(IMPACT_COLUMNS) {
            fields.push(column(m, PhysicalType::DOUBLE, Repetition::OPTIONAL, false));
        }
        fields.push(column(
            "error",
            PhysicalType::BYTE_ARRAY,
            Repetition::OPTIONAL,
            true,
        ));
        let schema = Arc::new(
            Type::group_type_builder("dispersion")
                .with_fields(fields)
                .build()?,
        );
        let props = Arc::new(
            WriterProperties::builder()
                .set_created_by(format!("tether {}", env!("CARGO_PKG_VERSION")))
                .build(),
        );
        let d = study.spec().inputs.len();
        Ok(ParquetSink {
            w: SerializedFileWriter::new(BufWriter::new(file), schema, props)?,
            saltelli,
            units: study.base().units().as_str().to_string(),
            d,
            index: Vec::new(),
            block: Vec::new(),
            inputs: vec![Vec::new(); d],
            metrics: vec![Vec::new(); table_metrics().len() + IMPACT_COLUMNS.len()],
            error: Vec::new(),
        })
    }

    /// Adds a row (flushing a full row group).
    pub fn push(&mut self, row: &RunRow) -> Result<(), parquet::errors::ParquetError> {
        self.index.push(row.index as i64);
        if self.saltelli {
            self.block
                .push(ByteArray::from(block_name(row.block).as_str()));
        }
        for (c, v) in self.inputs.iter_mut().zip(&row.inputs) {
            c.push(*v);
        }
        let values = row_metrics(row).into_iter().chain(row_impacts(row));
        for (c, v) in self.metrics.iter_mut().zip(values) {
            c.push(v);
        }
        self.error.push(row.result.as_ref().err().cloned());
        if self.index.len() >= ROW_GROUP {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), parquet::errors::ParquetError> {
        let n = self.index.len();
        if n == 0 {
            return Ok(());
        }
        let mut rg = self.w.next_row_group()?;
        let mut col = rg.next_column()?.expect("index");
        col.typed::<Int64Type>()
            .write_batch(&self.index, None, None)?;
        col.close()?;
        if self.saltelli {
            let mut col = rg.next_column()?.expect("block");
            col.typed::<ByteArrayType>()
                .write_batch(&self.block, None, None)?;
            col.close()?;
        }
        for c in &self.inputs {
            let mut col = rg.next_column()?.expect("input");
            col.typed::<DoubleType>().write_batch(c, None, None)?;
            col.close()?;
        }
        let units = vec![ByteArray::from(self.units.as_str()); n];
        let mut col = rg.next_column()?.expect("units");
        col.typed::<ByteArrayType>()
            .write_batch(&units, None, None)?;
        col.close()?;
        for c in &self.metrics {
            let vals: Vec<f64> = c.iter().flatten().copied().collect();
            let defs: Vec<i16> = c.iter().map(|v| v.is_some() as i16).collect();
            let mut col = rg.next_column()?.expect("metric");
            col.typed::<DoubleType>()
                .write_batch(&vals, Some(&defs), None)?;
            col.close()?;
        }
        let vals: Vec<ByteArray> = self
            .error
            .iter()
            .flatten()
            .map(|e| ByteArray::from(e.as_str()))
            .collect();
        let defs: Vec<i16> = self.error.iter().map(|v| v.is_some() as i16).collect();
        let mut col = rg.next_column()?.expect("error");
        col.typed::<ByteArrayType>()
            .write_batch(&vals, Some(&defs), None)?;
        col.close()?;
        rg.close()?;
        self.index.clear();
        self.block.clear();
        for c in self.inputs.iter_mut() {
            c.clear();
        }
        for c in self.metrics.iter_mut() {
            c.clear();
        }
        self.error.clear();
        let _ = self.d;
        Ok(())
    }

    /// Flushes the last row group, writes the footer and syncs the file.
    pub fn finish(mut self) -> Result<(), parquet::errors::ParquetError> {
        self.flush()?;
        let mut inner = self.w.into_inner()?;
        inner.flush()?;
        let f = inner
            .into_inner()
            .map_err(|e| parquet::errors::ParquetError::External(Box::new(e.into_error())))?;
        f.sync_all()?;
        Ok(())
    }
}

/// What a study wrote.
#[derive(Debug)]
pub struct Written {
    /// The report.
    pub report: Report,
    /// The files, final paths.
    pub files: Vec<PathBuf>,
}

fn out_err(path: &Path) -> impl Fn(std::io::Error) -> AppError + '_ {
    move |e| AppError::output(path, e)
}

fn pq_err(path: &Path) -> impl Fn(parquet::errors::ParquetError) -> AppError + '_ {
    move |e| AppError::output(path, std::io::Error::other(e.to_string()))
}

/// Files a front end adds to a study's outputs before they are committed
/// (the command line's figures): called with the staging outputs, the
/// collected columns and the report.
pub type Extra<'a> =
    dyn FnMut(&mut AtomicOutputs, &Collector, &Report) -> Result<(), AppError> + 'a;

/// Runs every run of `study` on `jobs` threads (stopped and reported by
/// `ctl`), streams the run tables and writes the statistics into `dir`
/// (all files committed together at the end; nothing is left on failure).
pub fn run_study(
    study: &Study,
    dir: &Path,
    jobs: Option<usize>,
    ctl: &Control,
) -> Result<Written, AppError> {
    run_study_with(study, dir, jobs, ctl, &mut |_, _, _| Ok(()))
}

/// As [`run_study`], with `extra` writing more files (figures) into the
/// staging outputs before the commit.
pub fn run_study_with(
    study: &Study,
    dir: &Path,
    jobs: Option<usize>,
    ctl: &Control,
    extra: &mut Extra,
) -> Result<Written, AppError> {
    let mut out = AtomicOutputs::with_owned(
        dir,
        &[
            CSV_FILE,
            PARQUET_FILE,
            STATISTICS_FILE,
            SENSITIVITY_FILE,
            REPORT_FILE,
        ],
    )?;
    let csv_path = dir.join(CSV_FILE);
    let pq_path = dir.join(PARQUET_FILE);
    let mut csv = csv::Writer::from_writer(BufWriter::new(out.create(CSV_FILE)?));
    csv.write_record(header(study))
        .map_err(|e| AppError::output(&csv_path, std::io::Error::other(e)))?;
    let mut pq = ParquetSink::new(out.create(PARQUET_FILE)?, study).map_err(pq_err(&pq_path))?;
    let mut acc = study.collector();
    study.run_range(0..study.runs(), jobs, ctl, &mut |row| {
        csv.write_record(record(study, &row))
            .map_err(|e| AppError::output(&csv_path, std::io::Error::other(e)))?;
        pq.push(&row).map_err(pq_err(&pq_path))?;
        acc.push(&row);
        Ok(())
    })?;
    let inner = csv
        .into_inner()
        .map_err(|e| AppError::output(&csv_path, std::io::Error::other(e.to_string())))?;
    inner
        .into_inner()
        .map_err(|e| AppError::output(&csv_path, e.into_error()))?
        .sync_all()
        .map_err(out_err(&csv_path))?;
    pq.finish().map_err(pq_err(&pq_path))?;
    let report = study.report(&acc);
    write_statistics(&mut out, dir, &report)?;
    extra(&mut out, &acc, &report)?;
    let files = out.commit()?;
    Ok(Written { report, files })
}

/// Writes `statistics.csv`, `sensitivity.csv` and `statistics.json`.
fn write_statistics(out: &mut AtomicOutputs, dir: &Path, r: &Report) -> Result<(), AppError> {
    let path = dir.join(STATISTICS_FILE);
    let e = |e: csv::Error| AppError::output(&path, std::io::Error::other(e));
    let mut w = csv::Writer::from_writer(out.create(STATISTICS_FILE)?);
    w.write_record(["metric", "statistic", "value", "ci_low", "ci_high", "n"])
        .map_err(e)?;
    let num = |x: f64| csv_number(Some(x));
    for s in &r.statistics {
        let mut rows = vec![("mean".to_string(), s.mean), ("std".to_string(), s.std)];
        for (k, p) in super::stats::PERCENTILES.enumerate() {
            rows.push((format!("p{p}"), s.percentiles[k]));
        }
        for (name, est) in rows {
            w.write_record([
                s.metric.clone(),
                name,
                num(est.value),
                num(est.ci_low),
                num(est.ci_high),
                s.n.to_string(),
            ])
            .map_err(e)?;
        }
    }
    if let Some(x) = &r.exceedance {
        w.write_record([
            x.metric.clone(),
            format!("P(>{})", csv_number(Some(x.threshold))),
            num(x.probability.value),
            num(x.probability.ci_low),
            num(x.probability.ci_high),
            x.runs.to_string(),
        ])
        .map_err(e)?;
    }
    w.flush().map_err(out_err(&path))?;
    drop(w);

    let path = dir.join(SENSITIVITY_FILE);
    let e = |e: csv::Error| AppError::output(&path, std::io::Error::other(e));
    let mut w = csv::Writer::from_writer(out.create(SENSITIVITY_FILE)?);
    w.write_record([
        "metric",
        "input",
        "spearman",
        "first_order",
        "first_order_ci_low",
        "first_order_ci_high",
        "total",
        "total_ci_low",
        "total_ci_high",
    ])
    .map_err(e)?;
    for s in &r.sensitivity {
        let mut rec = vec![s.metric.clone(), s.input.clone(), num(s.spearman)];
        match &s.sobol {
            Some(i) => {
                for est in [i.first, i.total] {
                    rec.extend([num(est.value), num(est.ci_low), num(est.ci_high)]);
                }
            }
            None => rec.extend(std::iter::repeat_n(String::new(), 6)),
        }
        w.write_record(rec).map_err(e)?;
    }
    w.flush().map_err(out_err(&path))?;
    drop(w);

    let path = dir.join(REPORT_FILE);
    let mut f = out.create(REPORT_FILE)?;
    let text = serde_json::to_string_pretty(r).map_err(|e| AppError::output(&path, e.into()))?;
    f.write_all(text.as_bytes())
        .and_then(|_| f.write_all(b"\n"))
        .map_err(out_err(&path))?;
    Ok(())
}

/// The collected columns of a study's runs without writing anything (the
/// Python package builds its table from the rows itself).
pub fn collect(study: &Study, jobs: Option<usize>, ctl: &Control) -> Result<Collector, AppError> {
    let mut acc = study.collector();
    study.run_range(0..study.runs(), jobs, ctl, &mut |row| {
        acc.push(&row);
        Ok(())
    })?;
    Ok(acc)
}
