//! `workspace.parquet`: the rows of `workspace.csv` as typed columns (Apache Parquet).
//!
//! | column | Parquet type | null when |
//! |---|---|---|
//! | `x`, `y`, `z` | `DOUBLE` | never |
//! | `inside` | `BOOLEAN` | never |
//! | `reason` | `BYTE_ARRAY` (`STRING`, dictionary) | the point is inside |
//! | `inverse_condition`, `max_joint_angle_deg`, `min_clearance_m`, `min_translational_stiffness_N_per_m` | `DOUBLE` | not computed (an earlier check failed; `pgk_sim::workspace::Point`) |
//!
//! Rows go in row groups of [`crate::columnar::ROW_GROUP`] × 4, Snappy pages; nothing in
//! the file depends on the time, the machine or the number of threads.

use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::column::writer::ColumnWriter;
use parquet::data_type::ByteArray;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::{ColumnPath, Type};
use pgk_sim::workspace::Point;

use crate::error::{Error, Result};

/// The rows' columns, in order.
pub const COLUMNS: [&str; 9] = [
    "x",
    "y",
    "z",
    "inside",
    "reason",
    "inverse_condition",
    "max_joint_angle_deg",
    "min_clearance_m",
    "min_translational_stiffness_N_per_m",
];

/// The file's name.
pub const PARQUET: &str = "workspace.parquet";

/// Rows per row group.
const ROWS: usize = crate::columnar::ROW_GROUP * 4;

/// The buffered rows of the current row group.
#[derive(Debug, Default)]
struct Buffer {
    xyz: [Vec<f64>; 3],
    inside: Vec<bool>,
    reason: (Vec<ByteArray>, Vec<i16>),
    /// The four optional quantities: present values and definition levels.
    values: [(Vec<f64>, Vec<i16>); 4],
}

/// Writes `workspace.parquet` chunk by chunk.
pub struct PointsParquet {
    path: PathBuf,
    writer: SerializedFileWriter<BufWriter<std::fs::File>>,
    buffer: Buffer,
}

impl std::fmt::Debug for PointsParquet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PointsParquet")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

fn parquet_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Input(format!("{}: writing Parquet: {e}", path.display()))
}

fn schema() -> parquet::errors::Result<Type> {
    let fields = COLUMNS
        .iter()
        .enumerate()
        .map(|(k, &name)| {
            let (physical, repetition) = match k {
                0..=2 => (Physical::DOUBLE, Repetition::REQUIRED),
                3 => (Physical::BOOLEAN, Repetition::REQUIRED),
                4 => (Physical::BYTE_ARRAY, Repetition::OPTIONAL),
                _ => (Physical::DOUBLE, Repetition::OPTIONAL),
            };
            let mut b = Type::primitive_type_builder(name, physical).with_repetition(repetition);
            if k == 4 {
                b = b.with_logical_type(Some(LogicalType::String));
            }
            b.build().map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    Type::group_type_builder("workspace")
        .with_fields(fields)
        .build()
}

impl PointsParquet {
    /// Creates `path` (new, as every file pgk writes: [`crate::output::create`]).
    pub fn create(path: &Path) -> Result<PointsParquet> {
        let schema = schema().map_err(|e| parquet_error(path, e))?;
        let file = crate::output::create(path)?;
        let props = WriterProperties::builder()
            .set_compression(parquet::basic::Compression::SNAPPY)
            .set_dictionary_enabled(false)
            .set_column_dictionary_enabled(ColumnPath::new(vec!["reason".to_owned()]), true)
            .build();
        let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props))
            .map_err(|e| parquet_error(path, e))?;
        Ok(PointsParquet {
            path: path.to_owned(),
            writer,
            buffer: Buffer::default(),
        })
    }

    /// Appends `points`' rows.
    pub fn push(&mut self, points: &[Point]) -> Result<()> {
        for p in points {
            let b = &mut self.buffer;
            for (col, &x) in b.xyz.iter_mut().zip(&p.position) {
                col.push(x);
            }
            b.inside.push(p.inside());
            match p.reason {
                Some(r) => {
                    b.reason.0.push(ByteArray::from(r.name()));
                    b.reason.1.push(1);
                }
                None => b.reason.1.push(0),
            }
            let values = [
                p.inverse_condition,
                p.max_joint_angle_deg,
                p.min_clearance_m,
                p.min_translational_stiffness,
            ];
            for ((present, level), x) in b.values.iter_mut().zip(values) {
                if x.is_nan() {
                    level.push(0);
                } else {
                    level.push(1);
                    present.push(x);
                }
            }
            if b.inside.len() == ROWS {
                self.flush()?;
            }
        }
        Ok(())
    }

    /// Writes the buffered rows as one row group.
    fn flush(&mut self) -> Result<()> {
        if self.buffer.inside.is_empty() {
            return Ok(());
        }
        let path = self.path.clone();
        let err = |e: parquet::errors::ParquetError| parquet_error(&path, e);
        let mut group = self.writer.next_row_group().map_err(err)?;
        let b = &mut self.buffer;
        for (k, name) in COLUMNS.iter().enumerate() {
            let mut col = group
                .next_column()
                .map_err(err)?
                .ok_or_else(|| parquet_error(&path, "fewer columns than the schema's"))?;
            let written = match (k, col.untyped()) {
                (0..=2, ColumnWriter::DoubleColumnWriter(w)) => {
                    w.write_batch(&b.xyz[k], None, None).map(|_| ())
                }
                (3, ColumnWriter::BoolColumnWriter(w)) => {
                    w.write_batch(&b.inside, None, None).map(|_| ())
                }
                (4, ColumnWriter::ByteArrayColumnWriter(w)) => w
                    .write_batch(&b.reason.0, Some(&b.reason.1), None)
                    .map(|_| ()),
                (5..=8, ColumnWriter::DoubleColumnWriter(w)) => {
                    let (present, level) = &b.values[k - 5];
                    w.write_batch(present, Some(level), None).map(|_| ())
                }
                _ => {
                    return Err(parquet_error(
                        &path,
                        format!("the schema's column `{name}` has another type"),
                    ));
                }
            };
            written.map_err(err)?;
            col.close().map_err(err)?;
        }
        group.close().map_err(err)?;
        *b = Buffer::default();
        Ok(())
    }

    /// Writes the last row group and the footer.
    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        let path = self.path.clone();
        let mut inner = self
            .writer
            .into_inner()
            .map_err(|e| parquet_error(&path, e))?;
        std::io::Write::flush(&mut inner).map_err(|e| Error::io(&path, e))
    }
}
