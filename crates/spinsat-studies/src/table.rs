//! The run table of a Monte Carlo study: one row per run — `run`, `seed`, the values it
//! applied (one column per drawn field), the metrics, `status` (`ok`, `invalid`: the draw
//! made a fixture that does not validate, `failed`: the model did not finish) and `error`
//! — as Parquet (Apache Arrow's `parquet` crate: pandas, polars, DuckDB, Spark and MATLAB
//! read it directly), or CSV.
//!
//! The bytes of a table depend only on its rows: the writer is always fed batches cut at
//! run indices that are multiples of [`BATCH`], and every other property is fixed. So
//! the table merged from shards is byte for byte the table of one unsharded run.

use std::fs::File;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::metrics::METRICS;

/// Rows per batch handed to the Parquet writer, cut at run indices that are multiples of
/// it.
pub const BATCH: u64 = 1024;
/// Rows per row group (a multiple of [`BATCH`]).
pub const ROW_GROUP: usize = 64 * 1024;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Its metrics are recorded.
    Ok,
    /// Its draw made a fixture that does not validate (the error names the field).
    Invalid,
    /// The model did not finish (diverged, spent its budget…).
    Failed,
}

impl Status {
    /// `ok`, `invalid` or `failed`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Invalid => "invalid",
            Status::Failed => "failed",
        }
    }

    fn parse(s: &str) -> Option<Status> {
        match s {
            "ok" => Some(Status::Ok),
            "invalid" => Some(Status::Invalid),
            "failed" => Some(Status::Failed),
            _ => None,
        }
    }
}

/// One run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRow {
    /// Its index, from 0.
    pub run: u64,
    /// The study's seed.
    pub seed: u64,
    /// The value applied to each drawn field (`None` when the draw itself failed).
    pub applied: Vec<Option<f64>>,
    /// The metrics, in the order of [`METRICS`] (`None`: not computed).
    pub metrics: Vec<Option<f64>>,
    /// How it ended.
    pub status: Status,
    /// Why it has no metrics.
    pub error: Option<String>,
}

/// A table that cannot be written or read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct TableError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

fn terr(path: &str, e: impl std::fmt::Display) -> TableError {
    TableError {
        path: path.into(),
        message: e.to_string(),
    }
}

/// The column layout: the drawn fields' names (the rest is fixed).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Names of the applied-value columns.
    pub applied: Vec<String>,
}

impl Layout {
    /// Every column name, in order.
    pub fn names(&self) -> Vec<String> {
        let mut v = vec!["run".to_string(), "seed".to_string()];
        v.extend(self.applied.iter().cloned());
        v.extend(METRICS.iter().map(|m| m.key.to_string()));
        v.extend(["status".to_string(), "error".to_string()]);
        v
    }

    fn schema(&self) -> SchemaRef {
        let mut fields = vec![
            Field::new("run", DataType::UInt64, false),
            Field::new("seed", DataType::UInt64, false),
        ];
        for n in self
            .applied
            .iter()
            .map(String::as_str)
            .chain(METRICS.iter().map(|m| m.key))
        {
            fields.push(Field::new(n, DataType::Float64, true));
        }
        fields.push(Field::new("status", DataType::Utf8, false));
        fields.push(Field::new("error", DataType::Utf8, true));
        Arc::new(Schema::new(fields))
    }

    fn batch(&self, schema: &SchemaRef, rows: &[RunRow]) -> Result<RecordBatch, String> {
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.run))),
            Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.seed))),
        ];
        for j in 0..self.applied.len() {
            cols.push(Arc::new(Float64Array::from_iter(
                rows.iter().map(|r| r.applied.get(j).copied().flatten()),
            )));
        }
        for j in 0..METRICS.len() {
            cols.push(Arc::new(Float64Array::from_iter(
                rows.iter().map(|r| r.metrics.get(j).copied().flatten()),
            )));
        }
        cols.push(Arc::new(StringArray::from_iter_values(
            rows.iter().map(|r| r.status.as_str()),
        )));
        cols.push(Arc::new(StringArray::from_iter(
            rows.iter().map(|r| r.error.as_deref()),
        )));
        RecordBatch::try_new(schema.clone(), cols).map_err(|e| e.to_string())
    }
}

/// Writes a run table as Parquet, rows in run order.
pub struct TableWriter<W: Write + Send> {
    writer: ArrowWriter<W>,
    layout: Layout,
    schema: SchemaRef,
    buf: Vec<RunRow>,
    last_run: Option<u64>,
    name: String,
}

impl<W: Write + Send> TableWriter<W> {
    /// A table of `layout` into `out` (named `name` in errors), with `metadata` as the
    /// file's key-value metadata.
    pub fn new(
        out: W,
        name: &str,
        layout: &Layout,
        metadata: Vec<(String, String)>,
    ) -> Result<TableWriter<W>, TableError> {
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_row_count(Some(ROW_GROUP))
            .set_max_row_group_bytes(None)
            .set_write_batch_size(BATCH as usize)
            .set_created_by(format!("spinsat {}", env!("CARGO_PKG_VERSION")))
            .set_key_value_metadata(Some(
                metadata
                    .into_iter()
                    .map(|(k, v)| KeyValue::new(k, v))
                    .collect(),
            ))
            .build();
        let schema = layout.schema();
        let writer =
            ArrowWriter::try_new(out, schema.clone(), Some(props)).map_err(|e| terr(name, e))?;
        Ok(TableWriter {
            writer,
            layout: layout.clone(),
            schema,
            buf: Vec::with_capacity(BATCH as usize),
            last_run: None,
            name: name.into(),
        })
    }

    /// The next row (run indices strictly increasing).
    pub fn push(&mut self, row: RunRow) -> Result<(), TableError> {
        if self.last_run.is_some_and(|l| row.run <= l) {
            return Err(terr(&self.name, format!("run {} out of order", row.run)));
        }
        if row.applied.len() != self.layout.applied.len() || row.metrics.len() != METRICS.len() {
            return Err(terr(
                &self.name,
                format!("run {}: wrong number of values", row.run),
            ));
        }
        self.last_run = Some(row.run);
        let boundary = (row.run + 1).is_multiple_of(BATCH);
        self.buf.push(row);
        if boundary {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), TableError> {
        if self.buf.is_empty() {
            return Ok(());
        }
        let batch = self
            .layout
            .batch(&self.schema, &self.buf)
            .map_err(|e| terr(&self.name, e))?;
        self.writer.write(&batch).map_err(|e| terr(&self.name, e))?;
        self.buf.clear();
        Ok(())
    }

    /// Write the rest and the footer; returns the output.
    pub fn finish(mut self) -> Result<W, TableError> {
        self.flush()?;
        self.writer.into_inner().map_err(|e| terr(&self.name, e))
    }
}

/// A run table read back: its layout and metadata, its rows streamed in batches.
pub struct TableReader {
    /// The layout.
    pub layout: Layout,
    /// The key-value metadata.
    pub metadata: Vec<(String, String)>,
    reader: parquet::arrow::arrow_reader::ParquetRecordBatchReader,
    name: String,
    pending: std::collections::VecDeque<RunRow>,
}

fn open(path: &Path) -> Result<ParquetRecordBatchReaderBuilder<File>, TableError> {
    let name = path.display().to_string();
    let f = File::open(path).map_err(|e| terr(&name, e))?;
    ParquetRecordBatchReaderBuilder::try_new(f)
        .map_err(|e| terr(&name, format!("not a Parquet file: {e}")))
}

fn layout_of(schema: &Schema, name: &str) -> Result<Layout, TableError> {
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    let m = METRICS.len();
    let ok = names.len() >= 4 + m
        && names[0] == "run"
        && names[1] == "seed"
        && names[names.len() - 2] == "status"
        && names[names.len() - 1] == "error";
    let applied: Vec<String> = if ok {
        names[2..names.len() - 2 - m]
            .iter()
            .map(|s| s.to_string())
            .collect()
    } else {
        Vec::new()
    };
    let layout = Layout { applied };
    if !ok || layout.names() != names {
        return Err(terr(
            name,
            format!("not a spinsat run table (columns: {})", names.join(", ")),
        ));
    }
    Ok(layout)
}

impl TableReader {
    /// Open a table.
    pub fn open(path: &Path) -> Result<TableReader, TableError> {
        let name = path.display().to_string();
        let b = open(path)?;
        let layout = layout_of(b.schema(), &name)?;
        let metadata = b
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .map(|kv| {
                kv.iter()
                    .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                    .collect()
            })
            .unwrap_or_default();
        let reader = b
            .with_batch_size(BATCH as usize)
            .build()
            .map_err(|e| terr(&name, e))?;
        Ok(TableReader {
            layout,
            metadata,
            reader,
            name,
            pending: Default::default(),
        })
    }

    /// The value of metadata key `key`.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn decode(&mut self, b: &RecordBatch) -> Result<(), TableError> {
        let bad = |what: &str| terr(&self.name, format!("column {what} has the wrong type"));
        let u64s = |i: usize| b.column(i).as_any().downcast_ref::<UInt64Array>();
        let f64s = |i: usize| b.column(i).as_any().downcast_ref::<Float64Array>();
        let strs = |i: usize| b.column(i).as_any().downcast_ref::<StringArray>();
        let (run, seed) = (
            u64s(0).ok_or_else(|| bad("run"))?,
            u64s(1).ok_or_else(|| bad("seed"))?,
        );
        let a = self.layout.applied.len();
        let m = METRICS.len();
        let floats: Vec<&Float64Array> = (2..2 + a + m)
            .map(|i| f64s(i).ok_or_else(|| bad(b.schema().field(i).name())))
            .collect::<Result<_, _>>()?;
        let status = strs(2 + a + m).ok_or_else(|| bad("status"))?;
        let error = strs(3 + a + m).ok_or_else(|| bad("error"))?;
        let opt = |c: &Float64Array, r: usize| (!c.is_null(r)).then(|| c.value(r));
        for r in 0..b.num_rows() {
            let st = Status::parse(status.value(r)).ok_or_else(|| {
                terr(
                    &self.name,
                    format!("run {}: status `{}`", run.value(r), status.value(r)),
                )
            })?;
            self.pending.push_back(RunRow {
                run: run.value(r),
                seed: seed.value(r),
                applied: floats[..a].iter().map(|c| opt(c, r)).collect(),
                metrics: floats[a..].iter().map(|c| opt(c, r)).collect(),
                status: st,
                error: (!error.is_null(r)).then(|| error.value(r).to_string()),
            });
        }
        Ok(())
    }
}

impl Iterator for TableReader {
    type Item = Result<RunRow, TableError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(r) = self.pending.pop_front() {
                return Some(Ok(r));
            }
            match self.reader.next()? {
                Ok(b) => {
                    if let Err(e) = self.decode(&b) {
                        return Some(Err(e));
                    }
                }
                Err(e) => return Some(Err(terr(&self.name, e))),
            }
        }
    }
}

/// One Float64 column of a table, read alone (memory: one value per run).
pub fn read_column(path: &Path, column: &str) -> Result<Vec<Option<f64>>, TableError> {
    let name = path.display().to_string();
    let b = open(path)?;
    let idx = b
        .schema()
        .fields()
        .iter()
        .position(|f| f.name() == column)
        .ok_or_else(|| terr(&name, format!("no column `{column}`")))?;
    let mask = ProjectionMask::leaves(b.parquet_schema(), [idx]);
    let reader = b
        .with_projection(mask)
        .build()
        .map_err(|e| terr(&name, e))?;
    let mut out = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| terr(&name, e))?;
        let c = batch
            .column(0)
            .as_any()
            .downcast_ref::<Float64Array>()
            .ok_or_else(|| terr(&name, format!("column `{column}` is not Float64")))?;
        out.extend((0..c.len()).map(|r| (!c.is_null(r)).then(|| c.value(r))));
    }
    Ok(out)
}

/// Write rows as CSV (the same columns; an empty field for a missing value).
pub fn write_csv(
    layout: &Layout,
    rows: impl Iterator<Item = Result<RunRow, TableError>>,
    out: impl Write,
) -> Result<(), TableError> {
    let mut w = csv::Writer::from_writer(out);
    let e = |x: csv::Error| terr("<csv>", x);
    w.write_record(layout.names()).map_err(e)?;
    let f = |v: &Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for row in rows {
        let r = row?;
        let mut rec = vec![r.run.to_string(), r.seed.to_string()];
        rec.extend(r.applied.iter().map(f));
        rec.extend(r.metrics.iter().map(f));
        rec.push(r.status.as_str().into());
        rec.push(r.error.clone().unwrap_or_default());
        w.write_record(&rec).map_err(e)?;
    }
    w.flush().map_err(|x| terr("<csv>", x))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(run: u64) -> RunRow {
        let ok = run % 7 != 3;
        RunRow {
            run,
            seed: 42,
            applied: vec![
                Some(run as f64 * 0.1),
                (!run.is_multiple_of(5)).then_some(-1.5),
            ],
            metrics: (0..METRICS.len())
                .map(|j| (ok && j != 6).then(|| run as f64 + j as f64 / 7.0))
                .collect(),
            status: if ok { Status::Ok } else { Status::Failed },
            error: (!ok).then(|| format!("t = 0.1 s: diverged, \"run\" {run}")),
        }
    }

    fn write(rows: impl Iterator<Item = RunRow>, layout: &Layout) -> Vec<u8> {
        let mut w =
            TableWriter::new(Vec::new(), "t", layout, vec![("k".into(), "v".into())]).unwrap();
        for r in rows {
            w.push(r).unwrap();
        }
        w.finish().unwrap()
    }

    #[test]
    fn a_table_reads_back_row_for_row_and_its_bytes_depend_only_on_the_rows() {
        let layout = Layout {
            applied: vec!["satellite.mass_kg".into(), "ips1.mass_kg".into()],
        };
        let n = 2 * BATCH + 17;
        let whole = write((0..n).map(row), &layout);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.parquet");
        std::fs::write(&p, &whole).unwrap();
        let mut r = TableReader::open(&p).unwrap();
        assert_eq!(r.layout, layout);
        assert_eq!(r.meta("k"), Some("v"));
        let back: Vec<RunRow> = r.by_ref().collect::<Result<_, _>>().unwrap();
        assert_eq!(back, (0..n).map(row).collect::<Vec<_>>());
        // Written again from what was read back: the same bytes.
        assert_eq!(write(back.into_iter(), &layout), whole);
        let col = read_column(&p, "peak_fd_n").unwrap();
        assert_eq!(col.len() as u64, n);
        assert_eq!(col[1], Some(1.0));
        assert_eq!(col[3], None);
        let mut csv = Vec::new();
        write_csv(&layout, TableReader::open(&p).unwrap(), &mut csv).unwrap();
        let text = String::from_utf8(csv).unwrap();
        assert!(text.starts_with("run,seed,satellite.mass_kg,ips1.mass_kg,peak_fd_n,"));
        assert!(
            text.contains("\"t = 0.1 s: diverged, \"\"run\"\" 3\""),
            "{}",
            &text[..400]
        );
    }

    #[test]
    fn rows_out_of_order_are_refused() {
        let layout = Layout { applied: vec![] };
        let mut w = TableWriter::new(Vec::new(), "t", &layout, vec![]).unwrap();
        let mut r = row(5);
        r.applied.clear();
        w.push(r.clone()).unwrap();
        let e = w.push(r).unwrap_err().to_string();
        assert!(e.contains("run 5 out of order"), "{e}");
    }
}
