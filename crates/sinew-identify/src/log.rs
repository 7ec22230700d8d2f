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

/// Why a log cannot be used. In a CSV ([`Log::from_csv`]) rows are counted from 1 for the
/// header line, so the first data row is row 2 (the line number in the file); in columns
/// given as arrays ([`Log::from_columns`]) a row is the 0-based index into them.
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
    /// A column given as an array has a different length than `t_s`
    /// ([`Log::from_columns`]).
    #[error("column `{column}` has {len} values, `t_s` has {expected}")]
    ColumnLength {
        /// The column's name.
        column: String,
        /// Its length.
        len: usize,
        /// The length of `t_s`.
        expected: usize,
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
            if let Some(&previous) = log.t.last()
                && !(t > previous)
            {
                return Err(LogError::TimeNotIncreasing { row, t, previous });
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

    /// The log from columns already in memory (Python's DataFrame or dict of arrays):
    /// `column(name)` returns the values of the column `name`, or `None` when there is no
    /// such column. The same checks as [`from_csv`](Self::from_csv), with rows named by their
    /// 0-based index; columns of a length other than `t_s`'s are [`LogError::ColumnLength`].
    ///
    /// # Errors
    /// [`LogError`] naming the column or row.
    pub fn from_columns<'a>(
        column: impl Fn(&str) -> Option<&'a [f64]>,
        columns: &LogColumns,
    ) -> Result<Self, LogError> {
        let get = |c: &str, what: &'static str| {
            column(c).ok_or_else(|| LogError::MissingColumn {
                column: c.to_string(),
                what,
            })
        };
        let t = get("t_s", "time, s")?;
        let rows = t.len();
        let group = |names: &[String], what: &'static str| -> Result<Vec<&'a [f64]>, LogError> {
            names
                .iter()
                .map(|c| {
                    let v = get(c, what)?;
                    if v.len() != rows {
                        return Err(LogError::ColumnLength {
                            column: c.clone(),
                            len: v.len(),
                            expected: rows,
                        });
                    }
                    Ok(v)
                })
                .collect()
        };
        let q = group(&columns.q, "joint angle, rad")?;
        let f = group(&columns.f, "gauge tension, N")?;
        let x = group(&columns.x, "actuator position, m")?;
        let named = std::iter::once(("t_s", t))
            .chain(columns.q.iter().map(String::as_str).zip(q.iter().copied()))
            .chain(columns.f.iter().map(String::as_str).zip(f.iter().copied()))
            .chain(columns.x.iter().map(String::as_str).zip(x.iter().copied()));
        for (name, values) in named {
            if let Some((row, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(LogError::NonFinite {
                    row,
                    column: name.to_string(),
                    value,
                });
            }
        }
        if let Some(row) = (1..rows).find(|&r| !(t[r] > t[r - 1])) {
            return Err(LogError::TimeNotIncreasing {
                row,
                t: t[row],
                previous: t[row - 1],
            });
        }
        if rows < MIN_ROWS {
            return Err(LogError::TooFewRows {
                rows,
                needed: MIN_ROWS,
            });
        }
        let rows_of = |g: &[&[f64]]| -> Vec<Vec<f64>> {
            (0..rows)
                .map(|r| g.iter().map(|c| c[r]).collect())
                .collect()
        };
        Ok(Log {
            t: t.to_vec(),
            q: rows_of(&q),
            f: rows_of(&f),
            x: rows_of(&x),
        })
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A 60-row log of one joint `j` and two tendons `a`, `b`, as CSV and as columns.
    fn sample() -> (String, Vec<(String, Vec<f64>)>) {
        let rows = 60;
        let t: Vec<f64> = (0..rows).map(|r| r as f64 * 1e-3).collect();
        let cols = vec![
            ("t_s".to_string(), t.clone()),
            ("q_j_rad".to_string(), t.iter().map(|t| t.sin()).collect()),
            ("f_a_n".to_string(), t.iter().map(|t| 5.0 + t).collect()),
            ("f_b_n".to_string(), t.iter().map(|t| 6.0 - t).collect()),
            ("x_a_m".to_string(), t.iter().map(|t| 1e-3 * t).collect()),
            ("x_b_m".to_string(), t.iter().map(|t| -1e-3 * t).collect()),
            ("alpha".to_string(), vec![0.0; rows]),
        ];
        let mut csv = cols
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>()
            .join(",");
        csv.push('\n');
        for r in 0..rows {
            let line: Vec<String> = cols.iter().map(|(_, v)| format!("{}", v[r])).collect();
            csv.push_str(&line.join(","));
            csv.push('\n');
        }
        (csv, cols)
    }

    fn lookup<'a>(cols: &'a [(String, Vec<f64>)]) -> impl Fn(&str) -> Option<&'a [f64]> + 'a {
        move |name| {
            cols.iter()
                .find(|(n, _)| n == name)
                .map(|(_, v)| v.as_slice())
        }
    }

    #[test]
    fn columns_and_csv_give_the_same_log() {
        let (csv, cols) = sample();
        let names = LogColumns::new(&["j"], &["a", "b"]);
        let a = Log::from_csv(&csv, &names).unwrap();
        let b = Log::from_columns(lookup(&cols), &names).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 60);
        assert_eq!(a.f[3], vec![5.003, 6.0 - 0.003]);
    }

    #[test]
    fn bad_columns_are_named() {
        let names = LogColumns::new(&["j"], &["a", "b"]);
        let (_, cols) = sample();
        let mut missing = cols.clone();
        missing.retain(|(n, _)| n != "x_b_m");
        assert!(matches!(
            Log::from_columns(lookup(&missing), &names),
            Err(LogError::MissingColumn { column, .. }) if column == "x_b_m"
        ));
        let mut short = cols.clone();
        short[2].1.pop();
        assert!(matches!(
            Log::from_columns(lookup(&short), &names),
            Err(LogError::ColumnLength { column, len: 59, expected: 60 }) if column == "f_a_n"
        ));
        let mut nan = cols.clone();
        nan[1].1[7] = f64::NAN;
        assert!(matches!(
            Log::from_columns(lookup(&nan), &names),
            Err(LogError::NonFinite { row: 7, column, .. }) if column == "q_j_rad"
        ));
        let mut back = cols.clone();
        back[0].1[9] = 0.0;
        assert!(matches!(
            Log::from_columns(lookup(&back), &names),
            Err(LogError::TimeNotIncreasing { row: 9, .. })
        ));
        let few: Vec<(String, Vec<f64>)> = cols
            .iter()
            .map(|(n, v)| (n.clone(), v[..10].to_vec()))
            .collect();
        assert!(matches!(
            Log::from_columns(lookup(&few), &names),
            Err(LogError::TooFewRows { rows: 10, .. })
        ));
    }
}
