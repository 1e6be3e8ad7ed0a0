//! CSV output (and a small reader) for simulated trajectories.
//!
//! The format is plain: a header `t [s],<columns...>` and one line per
//! sample, every number printed by [`format_number`] (Rust's `{:.10e}`),
//! the rule of `runtime::csv`, which generated code calls too. A column with a unit is
//! headed `name [unit]` (`P [bar]`): one field, no quotes, which every CSV
//! reader takes as the column's name. This module only formats and parses
//! text; it must not run models, pick file names or open files itself.

use std::io::{self, Write};

use super::trajectory::Trajectory;
use crate::runtime::csv::{fields, header_line, push_number, push_row};

/// Formats one value the way every CSV writer of bgc does: `{:.10e}`
/// (e.g. `3.3333333333e-4`, `1.0000000000e0`, `-2.5000000000e7`; `NaN`,
/// `inf` and `-inf` for non-finite values), with `-0` written as `0`.
pub fn format_number(v: f64) -> String {
    let mut s = String::new();
    push_number(&mut s, v);
    s
}

/// A streaming CSV writer: writes the header on creation, then one row per
/// [`CsvWriter::write_row`] call, so a run that fails half-way keeps the rows
/// it produced.
///
/// It does not buffer: wrap a file in [`std::io::BufWriter`] for speed (its
/// drop flushes whatever was written, also on an early error return).
pub struct CsvWriter<W: Write> {
    out: W,
    columns: usize,
    line: String,
}

impl<W: Write> CsvWriter<W> {
    /// Writes the header `t [s],<fields...>` to `out` (see [`fields`]) and
    /// returns a writer for rows of `fields.len()` values. A field holding
    /// a comma, a quote or a line break is refused (`InvalidInput`), since
    /// it would break the unquoted header.
    pub fn new(mut out: W, fields: &[String]) -> io::Result<Self> {
        let Some(line) = header_line(fields) else {
            let bad = fields.iter().find(|f| f.contains([',', '"', '\n', '\r']));
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "output name {:?} cannot be written as a CSV header field",
                    bad.map_or("", |s| s.as_str())
                ),
            ));
        };
        out.write_all(line.as_bytes())?;
        Ok(CsvWriter {
            out,
            columns: fields.len(),
            line,
        })
    }

    /// Writes one sample: time `t` then `values` (one per header name; a
    /// different count is refused with `InvalidInput`).
    pub fn write_row(&mut self, t: f64, values: &[f64]) -> io::Result<()> {
        if values.len() != self.columns {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "row at t = {} has {} values, the header has {}",
                    format_number(t),
                    values.len(),
                    self.columns
                ),
            ));
        }
        self.line.clear();
        push_row(&mut self.line, t, values);
        self.out.write_all(self.line.as_bytes())
    }

    /// Flushes the underlying writer.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// Flushes and gives back the underlying writer.
    pub fn into_inner(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Writes a whole trajectory as CSV: header `t [s],<columns...>` with their
/// units, then one line per sample.
pub fn write_csv(w: &mut dyn Write, traj: &Trajectory) -> io::Result<()> {
    let mut csv = CsvWriter::new(w, &fields(&traj.names, &traj.units))?;
    for (t, row) in traj.times.iter().zip(&traj.rows) {
        csv.write_row(*t, row)?;
    }
    csv.flush()
}

/// Reads CSV text as written by [`write_csv`]: returns the header fields
/// (including the leading `t`) and the rows (each including its time as the
/// first value). Blank lines and comment lines (`#` first: the line `bgc
/// sweep` writes after a point that failed) are skipped; `\r\n` line ends
/// and spaces around fields are accepted. Errors name the line (1-based) and
/// what is wrong.
pub fn read_csv(text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or("CSV text has no header line")?;
    let header: Vec<String> = header.split(',').map(|f| f.trim().to_string()).collect();
    let mut rows = Vec::new();
    for (i, line) in lines {
        let row = line
            .split(',')
            .enumerate()
            .map(|(c, f)| {
                f.trim().parse::<f64>().map_err(|_| {
                    format!(
                        "line {}: field {} ({:?}) is not a number",
                        i + 1,
                        c + 1,
                        f.trim()
                    )
                })
            })
            .collect::<Result<Vec<f64>, String>>()?;
        if row.len() != header.len() {
            return Err(format!(
                "line {}: {} fields, the header has {}",
                i + 1,
                row.len(),
                header.len()
            ));
        }
        rows.push(row);
    }
    Ok((header, rows))
}
