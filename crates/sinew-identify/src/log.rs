//! A logged motion of one finger, read from the CSV that `sinew simulate` writes per finger
//! (`sinew_scenario::report::csv`) or that a real hand's logger writes in the same form.
//!
//! Columns (header names, SI units; any order; every other column is ignored):
//!
//! | column | unit | what | required |
//! |---|---|---|---|
//! | `t_s` | s | time, strictly increasing | yes |
//! | `q_<joint>_rad` | rad | joint angle, one per joint of the finger | yes |
//! | `f_<tendon>_n` | N | tension as the gauge reads it, one per tendon | yes |
//! | `x_<tendon>_m` | m | actuator position (pulled in positive), one per tendon | yes |
//!
//! Every value must be a finite number. At least [`MIN_ROWS`] rows.

use std::fmt;

/// The fewest rows a log may have.
pub const MIN_ROWS: usize = 50;

/// Why a log cannot be used. Rows are counted from 1 for the header line, so the first data
/// row is row 2 (the line number in the file).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// The text has no header line.
    #[error("the log is empty (no header line)")]
    Empty,
    /// A column the finger needs is not in the header.
    #[error("the log has no column `{column}` ({what})")]
    MissingColumn {
        /// The column's name.
        column: String,
        /// What it holds.
        what: &'static str,
    },
    /// A column name appears twice in the header.
    #[error("the log's header has the column `{column}` twice")]
    DuplicateColumn {
        /// The column's name.
        column: String,
    },
    /// A row has a different number of fields than the header.
    #[error("row {row}: {found} fields, the header has {expected}")]
    RaggedRow {
        /// The line number.
        row: usize,
        /// Fields found.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// A field is not a number.
    #[error("row {row}, column `{column}`: `{text}` is not a number")]
    NotANumber {
        /// The line number.
        row: usize,
        /// The column's name.
        column: String,
        /// The field.
        text: String,
    },
    /// A field is NaN or infinite.
    #[error("row {row}, column `{column}`: {value} is not finite")]
    NonFinite {
        /// The line number.
        row: usize,
        /// The column's name.
        column: String,
        /// The value.
        value: f64,
    },
    /// Time does not increase.
    #[error("row {row}, column `t_s`: time {t} s does not increase (the row before: {previous} s)")]
    TimeNotIncreasing {
        /// The line number.
        row: usize,
        /// Its time, s.
        t: f64,
        /// The previous row's time, s.
        previous: f64,
    },
    /// Too few rows to fit anything.
    #[error("the log has {rows} data rows; at least {needed} are needed")]
    TooFewRows {
        /// Data rows found.
        rows: usize,
        /// The least accepted.
        needed: usize,
    },
}

/// A finger's logged motion: time, joint angles, gauge tensions and actuator positions,
/// one row per sample (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    /// Time of each row, s (strictly increasing).
    pub t: Vec<f64>,
    /// Joint angles, `q[row][joint]`, rad, joints in the finger's order.
    pub q: Vec<Vec<f64>>,
    /// Gauge tensions, `f[row][tendon]`, N, tendons in the finger's order.
    pub f: Vec<Vec<f64>>,
    /// Actuator positions, `x[row][tendon]`, m.
    pub x: Vec<Vec<f64>>,
}

/// The column names of a finger's log, in the order [`Log`] stores them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogColumns {
    /// `q_<joint>_rad`, one per joint.
    pub q: Vec<String>,
    /// `f_<tendon>_n`, one per tendon.
    pub f: Vec<String>,
    /// `x_<tendon>_m`, one per tendon.
    pub x: Vec<String>,
}

impl LogColumns {
    /// The columns for joints `joints` and tendons `tendons`.
    pub fn new<J: fmt::Display, T: fmt::Display>(joints: &[J], tendons: &[T]) -> Self {
        Self {
            q: joints.iter().map(|j| format!("q_{j}_rad")).collect(),
            f: tendons.iter().map(|k| format!("f_{k}_n")).collect(),
            x: tendons.iter().map(|k| format!("x_{k}_m")).collect(),
        }
    }

    /// The columns of `finger`'s log.
    pub fn of_finger(finger: &sinew_urdf::Finger) -> Self {
        let tendons: Vec<&str> = finger.tendons().iter().map(|t| t.name()).collect();
        Self::new(finger.joints(), &tendons)
    }
}

impl Log {
    /// Reads the CSV `text` for the columns `columns` (see the module docs).
    ///
    /// # Errors
    /// [`LogError`] naming the column or row: a missing or duplicate column, a ragged row, a
    /// field that is not a finite number, time that does not increase, fewer than
    /// [`MIN_ROWS`] rows.
    pub fn from_csv(text: &str, columns: &LogColumns) -> Result<Self, LogError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or(LogError::Empty)?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        for (i, a) in names.iter().enumerate() {
            if names[..i].contains(a) {
                return Err(LogError::DuplicateColumn {
                    column: (*a).to_string(),
                });
            }
        }
        let find = |c: &str, what: &'static str| -> Result<usize, LogError> {
            names
                .iter()
                .position(|n| *n == c)
                .ok_or_else(|| LogError::MissingColumn {
                    column: c.to_string(),
                    what,
                })
        };
        let t_col = find("t_s", "time, s")?;
        let q_cols = (columns.q.iter().map(|c| find(c, "joint angle, rad")))
            .collect::<Result<Vec<_>, _>>()?;
        let f_cols = (columns.f.iter().map(|c| find(c, "gauge tension, N")))
            .collect::<Result<Vec<_>, _>>()?;
        let x_cols = (columns.x.iter().map(|c| find(c, "actuator position, m")))
            .collect::<Result<Vec<_>, _>>()?;
        let mut log = Log {
            t: Vec::new(),
            q: Vec::new(),
            f: Vec::new(),
            x: Vec::new(),
        };
        let mut fields: Vec<&str> = Vec::with_capacity(names.len());
        for (line, l) in lines {
            let row = line + 1;
            fields.clear();
            fields.extend(l.split(',').map(str::trim));
            if fields.len() != names.len() {
                return Err(LogError::RaggedRow {
                    row,
                    found: fields.len(),
                    expected: names.len(),
                });
            }
            let value = |c: usize| -> Result<f64, LogError> {
                let v: f64 = fields[c].parse().map_err(|_| LogError::NotANumber {
                    row,
                    column: names[c].to_string(),
                    text: fields[c].to_string(),
                })?;
                if !v.is_finite() {
                    return Err(LogError::NonFinite {
                        row,
                        column: names[c].to_string(),
                        value: v,
                    });
                }
                Ok(v)
            };
            let t = value(t_col)?;
            if let Some(&previous) = log.t.last() {
                if !(t > previous) {
                    return Err(LogError::TimeNotIncreasing { row, t, previous });
                }
            }
            log.t.push(t);
            log.q
                .push(q_cols.iter().map(|&c| value(c)).collect::<Result<_, _>>()?);
            log.f
                .push(f_cols.iter().map(|&c| value(c)).collect::<Result<_, _>>()?);
            log.x
                .push(x_cols.iter().map(|&c| value(c)).collect::<Result<_, _>>()?);
        }
        if log.t.len() < MIN_ROWS {
            return Err(LogError::TooFewRows {
                rows: log.t.len(),
                needed: MIN_ROWS,
            });
        }
        Ok(log)
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the log has no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}
