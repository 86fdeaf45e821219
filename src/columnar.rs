//! `results.parquet`: the rows of a study's `results.csv` as typed columns (Apache
//! Parquet), which pandas, polars, DuckDB and Spark read directly, without parsing text.
//!
//! **Key design decision:** the file is written from `results.csv` read back, in the same
//! pass that ranks it ([`crate::study`]'s `finish`), so a single run, a resumed run and a
//! merge of shards write the same bytes, and the two files cannot disagree. The columns,
//! their names and their order are `results.csv`'s; each value is the one its CSV cell
//! reads back to (the CSV's decimals round-trip, so the doubles are the same bits):
//!
//! | columns | Parquet type | null when |
//! |---|---|---|
//! | `design` | `INT64` | never |
//! | each axis column (`guide.tilt_deg`, `key[1]` …) | `DOUBLE` | never |
//! | `task` | `BYTE_ARRAY` (`STRING`) | never |
//! | `feasible` | `BOOLEAN` | never |
//! | `reason` | `BYTE_ARRAY` (`STRING`) | the row is feasible |
//! | `saturated` | `BOOLEAN` | the row failed |
//! | every other metric (`peak_force_N_1` …) | `DOUBLE` | the row failed, or the CSV cell is empty (a time of a static pose grid) |
//!
//! Rows go in row groups of [`ROW_GROUP`], so memory does not grow with the study. Pages
//! are Snappy-compressed; the axis, `task` and `reason` columns are dictionary-encoded
//! (their values repeat), the metrics plain (theirs mostly do not). Nothing in the file
//! depends on the time, the machine or the number of threads.

use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::column::writer::ColumnWriter;
use parquet::data_type::ByteArray;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::{ColumnPath, Type};
use pgk_sim::metric::Metric;
use pgk_sim::sizing::RunSizing;

use crate::error::{Error, Result};

/// The file's name beside `results.csv`.
pub const RESULTS_PARQUET: &str = "results.parquet";

/// Rows per row group: about 10 MB of buffered values for a study of a few axes.
pub const ROW_GROUP: usize = 16_384;

/// One optional column's buffered values: the present values and, per row, whether it is
/// present (Parquet's definition level, 1 or 0).
#[derive(Debug, Default)]
struct Optional<T> {
    values: Vec<T>,
    defined: Vec<i16>,
}

impl<T> Optional<T> {
    fn push(&mut self, v: Option<T>) {
        self.defined.push(i16::from(v.is_some()));
        self.values.extend(v);
    }

    fn clear(&mut self) {
        self.values.clear();
        self.defined.clear();
    }
}

/// The buffered columns of the current row group, in the file's order.
#[derive(Debug, Default)]
struct Columns {
    design: Vec<i64>,
    axes: Vec<Vec<f64>>,
    task: Vec<ByteArray>,
    feasible: Vec<bool>,
    reason: Optional<ByteArray>,
    /// Per actuator metric and leg, in `results.csv`'s order.
    actuators: Vec<Optional<f64>>,
    /// Per run-level metric ([`Metric::RUN`]), `saturated` as 1 or 0.
    run: Vec<Optional<f64>>,
}

/// Writes `results.parquet` row by row.
pub struct ResultsParquet {
    path: PathBuf,
    writer: SerializedFileWriter<BufWriter<std::fs::File>>,
    slots: Vec<Slot>,
    columns: Columns,
}

impl std::fmt::Debug for ResultsParquet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ResultsParquet")
            .field("path", &self.path)
            .field("rows", &self.columns.design.len())
            .finish_non_exhaustive()
    }
}

fn parquet_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Input(format!("{}: writing Parquet: {e}", path.display()))
}

/// What a column of the file holds, in the file's order ([`slots`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    Design,
    /// The k-th axis column.
    Axis(usize),
    Task,
    Feasible,
    Reason,
    /// The k-th per-actuator column (metric-major, legs 1–6).
    Actuator(usize),
    /// The k-th run-level metric of [`Metric::RUN`].
    Run(usize),
}

/// The columns of a study with `axes` axis columns, in `results.csv`'s order.
fn slots(axes: usize) -> Vec<Slot> {
    let mut v = vec![Slot::Design];
    v.extend((0..axes).map(Slot::Axis));
    v.extend([Slot::Task, Slot::Feasible, Slot::Reason]);
    v.extend((0..Metric::ACTUATOR.len() * 6).map(Slot::Actuator));
    v.extend((0..Metric::RUN.len()).map(Slot::Run));
    v
}

/// The file's schema: `results.csv`'s columns, named as its header names them
/// (`axis_names`: [`crate::study::AxisColumns`]'s names; `metrics`:
/// [`crate::study::metric_columns`]).
fn schema(axis_names: &[String], metrics: &[String]) -> parquet::errors::Result<Type> {
    let fields = slots(axis_names.len())
        .into_iter()
        .map(|slot| {
            let (name, physical, string, required) = match slot {
                Slot::Design => ("design", Physical::INT64, false, true),
                Slot::Axis(k) => (axis_names[k].as_str(), Physical::DOUBLE, false, true),
                Slot::Task => ("task", Physical::BYTE_ARRAY, true, true),
                Slot::Feasible => ("feasible", Physical::BOOLEAN, false, true),
                Slot::Reason => ("reason", Physical::BYTE_ARRAY, true, false),
                Slot::Actuator(k) => (metrics[k].as_str(), Physical::DOUBLE, false, false),
                Slot::Run(k) => {
                    let physical = if boolean(Metric::RUN[k]) {
                        Physical::BOOLEAN
                    } else {
                        Physical::DOUBLE
                    };
                    (Metric::RUN[k].key(), physical, false, false)
                }
            };
            let repetition = if required {
                Repetition::REQUIRED
            } else {
                Repetition::OPTIONAL
            };
            let mut b = Type::primitive_type_builder(name, physical).with_repetition(repetition);
            if string {
                b = b.with_logical_type(Some(LogicalType::String));
            }
            b.build().map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    Type::group_type_builder("results")
        .with_fields(fields)
        .build()
}

/// Whether `m`'s column holds booleans (`true`/`false` in `results.csv`).
fn boolean(m: Metric) -> bool {
    m == Metric::Saturated
}

/// `x`, or null for NaN (an empty CSV cell).
fn defined(x: f64) -> Option<f64> {
    (!x.is_nan()).then_some(x)
}

impl ResultsParquet {
    /// Creates `path` for a study whose axis columns are `axis_names`, with the metric
    /// columns `metric_names` (one per leg of each of [`Metric::ACTUATOR`], then one per
    /// [`Metric::RUN`]).
    pub fn create(
        path: &Path,
        axis_names: &[String],
        metric_names: &[String],
    ) -> Result<ResultsParquet> {
        if metric_names.len() != Metric::ACTUATOR.len() * 6 + Metric::RUN.len() {
            return Err(parquet_error(path, "not one column per metric and leg"));
        }
        let schema = schema(axis_names, metric_names).map_err(|e| parquet_error(path, e))?;
        let file = crate::output::create(path)?;
        // Dictionaries only where values repeat (a metric's are mostly distinct: its
        // dictionary would be the values again, plus an index per row).
        let mut props = WriterProperties::builder()
            .set_compression(parquet::basic::Compression::SNAPPY)
            .set_dictionary_enabled(false);
        for name in axis_names
            .iter()
            .map(String::as_str)
            .chain(["task", "reason"])
        {
            props =
                props.set_column_dictionary_enabled(ColumnPath::new(vec![name.to_owned()]), true);
        }
        let props = props.build();
        let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props))
            .map_err(|e| parquet_error(path, e))?;
        let columns = Columns {
            axes: vec![Vec::with_capacity(ROW_GROUP); axis_names.len()],
            actuators: (0..Metric::ACTUATOR.len() * 6)
                .map(|_| Optional::default())
                .collect(),
            run: (0..Metric::RUN.len())
                .map(|_| Optional::default())
                .collect(),
            ..Columns::default()
        };
        Ok(ResultsParquet {
            path: path.to_owned(),
            writer,
            slots: slots(axis_names.len()),
            columns,
        })
    }

    /// Appends the row of `design` (whose axis values are `axes`, in the schema's order)
    /// and `task`: its metrics, or why it failed.
    pub fn push(
        &mut self,
        design: u64,
        axes: &[f64],
        task: &str,
        result: &std::result::Result<RunSizing, String>,
    ) -> Result<()> {
        let c = &mut self.columns;
        debug_assert_eq!(axes.len(), c.axes.len());
        c.design
            .push(i64::try_from(design).map_err(|e| parquet_error(&self.path, e))?);
        for (col, &x) in c.axes.iter_mut().zip(axes) {
            col.push(x);
        }
        c.task.push(ByteArray::from(task));
        c.feasible.push(result.is_ok());
        match result {
            Ok(z) => {
                c.reason.push(None);
                let mut k = 0;
                for m in Metric::ACTUATOR {
                    for a in &z.actuators {
                        c.actuators[k].push(defined(m.of_actuator(a)));
                        k += 1;
                    }
                }
                for (col, m) in c.run.iter_mut().zip(Metric::RUN) {
                    col.push(defined(m.worst_in(z)));
                }
            }
            Err(reason) => {
                c.reason.push(Some(ByteArray::from(reason.as_str())));
                for col in c.actuators.iter_mut().chain(&mut c.run) {
                    col.push(None);
                }
            }
        }
        if c.design.len() == ROW_GROUP {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes the buffered rows as one row group.
    fn flush(&mut self) -> Result<()> {
        if self.columns.design.is_empty() {
            return Ok(());
        }
        let path = self.path.clone();
        let err = |e: parquet::errors::ParquetError| parquet_error(&path, e);
        let mut group = self.writer.next_row_group().map_err(err)?;
        let c = &mut self.columns;
        for &slot in &self.slots {
            let mut col = group
                .next_column()
                .map_err(err)?
                .ok_or_else(|| parquet_error(&path, "fewer columns than the schema's"))?;
            let optional_f64 = |w: &mut parquet::column::writer::ColumnWriterImpl<'_, _>,
                                o: &Optional<f64>| {
                w.write_batch(&o.values, Some(&o.defined), None).map(|_| ())
            };
            let written = match (slot, col.untyped()) {
                (Slot::Design, ColumnWriter::Int64ColumnWriter(w)) => {
                    w.write_batch(&c.design, None, None).map(|_| ())
                }
                (Slot::Axis(k), ColumnWriter::DoubleColumnWriter(w)) => {
                    w.write_batch(&c.axes[k], None, None).map(|_| ())
                }
                (Slot::Task, ColumnWriter::ByteArrayColumnWriter(w)) => {
                    w.write_batch(&c.task, None, None).map(|_| ())
                }
                (Slot::Feasible, ColumnWriter::BoolColumnWriter(w)) => {
                    w.write_batch(&c.feasible, None, None).map(|_| ())
                }
                (Slot::Reason, ColumnWriter::ByteArrayColumnWriter(w)) => w
                    .write_batch(&c.reason.values, Some(&c.reason.defined), None)
                    .map(|_| ()),
                (Slot::Actuator(k), ColumnWriter::DoubleColumnWriter(w)) => {
                    optional_f64(w, &c.actuators[k])
                }
                (Slot::Run(k), ColumnWriter::BoolColumnWriter(w)) => {
                    let o = &c.run[k];
                    let values: Vec<bool> = o.values.iter().map(|&x| x != 0.0).collect();
                    w.write_batch(&values, Some(&o.defined), None).map(|_| ())
                }
                (Slot::Run(k), ColumnWriter::DoubleColumnWriter(w)) => optional_f64(w, &c.run[k]),
                _ => {
                    return Err(parquet_error(
                        &path,
                        format!("the schema's column for {slot:?} has another type"),
                    ));
                }
            };
            written.map_err(err)?;
            col.close().map_err(err)?;
        }
        group.close().map_err(err)?;
        c.design.clear();
        c.axes.iter_mut().for_each(Vec::clear);
        c.task.clear();
        c.feasible.clear();
        c.reason.clear();
        c.actuators
            .iter_mut()
            .chain(&mut c.run)
            .for_each(Optional::clear);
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

#[cfg(test)]
mod tests {
    use super::*;
    use parquet::file::reader::{FileReader as _, SerializedFileReader};
    use parquet::record::Field;
    use pgk_sim::sizing::ActuatorSizing;

    /// A row of the test: design, task, result.
    struct Row {
        task: String,
        result: std::result::Result<RunSizing, String>,
    }

    /// Row `k` of the test: every seventh fails; the rest have metrics made from `k`, a
    /// NaN (an empty cell) among them.
    fn row(k: u64) -> Row {
        let result = if k % 7 == 3 {
            Err(format!("leg {} cannot reach", k % 6 + 1))
        } else {
            let x = k as f64;
            let actuators = core::array::from_fn(|i| ActuatorSizing {
                leg: i + 1,
                peak_force: x + i as f64 * 0.5,
                peak_force_time: if k.is_multiple_of(5) {
                    f64::NAN
                } else {
                    x * 1e-3
                },
                ..ActuatorSizing::default()
            });
            Ok(RunSizing {
                actuators,
                saturated: k.is_multiple_of(2),
                all_actuator_min_afi: x.sqrt(),
                min_inverse_condition: 1.0 / (1.0 + x),
                min_clearance: x * 1e-3 - 0.01,
                // Unchecked geometry is null.
                max_joint_angle: if k.is_multiple_of(7) { f64::NAN } else { x },
                max_deflection: x * 1e-6,
                min_translational_stiffness: if k.is_multiple_of(3) {
                    f64::NAN
                } else {
                    1e6 * x
                },
                workspace_volume_m3: f64::NAN,
                workspace_inside_fraction: if k.is_multiple_of(3) {
                    x * 1e-3
                } else {
                    f64::NAN
                },
            })
        };
        Row {
            task: format!("task {}", k % 3),
            result,
        }
    }

    /// More rows than two row groups: each read back as written, in order, in three
    /// groups.
    #[test]
    fn rows_span_row_groups_and_read_back_as_written() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join(RESULTS_PARQUET);
        let axes = ["rod.length".to_owned(), "guide.tilt_deg[1]".to_owned()];
        let names: Vec<String> = Metric::ACTUATOR
            .iter()
            .flat_map(|m| (1..=6).map(move |leg| format!("{}_{leg}", m.key())))
            .chain(Metric::RUN.map(|m| m.key().to_owned()))
            .collect();
        let mut w = ResultsParquet::create(&path, &axes, &names).expect("create");
        let n = 2 * ROW_GROUP as u64 + 5;
        for k in 0..n {
            let r = row(k);
            w.push(k, &[0.5 + k as f64, -(k as f64)], &r.task, &r.result)
                .expect("push");
        }
        w.finish().expect("finish");
        let reader =
            SerializedFileReader::new(std::fs::File::open(&path).expect("open")).expect("read");
        assert_eq!(reader.metadata().num_row_groups(), 3);
        let mut count = 0;
        for (k, r) in reader.get_row_iter(None).expect("rows").enumerate() {
            let r = r.expect("row");
            let k = k as u64;
            let want = row(k);
            let f: Vec<&Field> = r.get_column_iter().map(|(_, f)| f).collect();
            assert_eq!(f.len(), 1 + 2 + 3 + names.len());
            assert_eq!(f[0], &Field::Long(k as i64));
            assert_eq!(f[1], &Field::Double(0.5 + k as f64));
            assert_eq!(f[2], &Field::Double(-(k as f64)));
            assert_eq!(f[3], &Field::Str(want.task.clone()));
            assert_eq!(f[4], &Field::Bool(want.result.is_ok()));
            match &want.result {
                Err(reason) => {
                    assert_eq!(f[5], &Field::Str(reason.clone()));
                    assert!(f[6..].iter().all(|x| **x == Field::Null), "row {k}");
                }
                Ok(z) => {
                    assert_eq!(f[5], &Field::Null);
                    let mut j = 6;
                    for m in Metric::ACTUATOR {
                        for a in &z.actuators {
                            let v = m.of_actuator(a);
                            let expected = if v.is_nan() {
                                Field::Null
                            } else {
                                Field::Double(v)
                            };
                            assert_eq!(f[j], &expected, "row {k}, {}", names[j - 6]);
                            j += 1;
                        }
                    }
                    assert_eq!(f[j], &Field::Bool(z.saturated));
                    assert_eq!(f[j + 1], &Field::Double(z.all_actuator_min_afi));
                    assert_eq!(f[j + 2], &Field::Double(z.min_inverse_condition));
                    assert_eq!(f[j + 3], &Field::Double(z.min_clearance));
                    let angle = if z.max_joint_angle.is_nan() {
                        Field::Null
                    } else {
                        Field::Double(z.max_joint_angle)
                    };
                    assert_eq!(f[j + 4], &angle);
                    assert_eq!(f[j + 5], &Field::Double(z.max_deflection));
                    let k_min = if z.min_translational_stiffness.is_nan() {
                        Field::Null
                    } else {
                        Field::Double(z.min_translational_stiffness)
                    };
                    assert_eq!(f[j + 6], &k_min);
                    assert_eq!(f[j + 7], &Field::Null);
                    let fraction = if z.workspace_inside_fraction.is_nan() {
                        Field::Null
                    } else {
                        Field::Double(z.workspace_inside_fraction)
                    };
                    assert_eq!(f[j + 8], &fraction);
                }
            }
            count += 1;
        }
        assert_eq!(count, n);
    }
}
