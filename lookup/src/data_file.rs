//! The project's data files: `#` comment lines, one header row, then numeric rows.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Why a data file could not be used; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A row is malformed (wrong field count, text where a number belongs).
    #[error("{path}: line {line}: {reason}")]
    Row {
        path: PathBuf,
        line: u64,
        reason: String,
    },
    /// A required column is missing from the header.
    #[error("{path}: no column \"{column}\" (header has: {header})")]
    MissingColumn {
        path: PathBuf,
        column: String,
        header: String,
    },
    /// The file holds a header but no data.
    #[error("{path}: no data rows")]
    Empty { path: PathBuf },
    /// The columns parse but do not make a valid table.
    #[error("{path}: {reason}")]
    Table { path: PathBuf, reason: String },
}

/// A numeric table read from CSV, addressed by column name.
#[derive(Debug, Clone)]
pub struct DataFile {
    path: PathBuf,
    header: Vec<String>,
    columns: HashMap<String, Vec<f64>>,
    /// Where the data rows lie in the file: (first row, its 1-based line) at the start and
    /// wherever the rows' lines jump (a quoted field spanning lines), so a row's line is found
    /// without keeping one per row (a day-long 1 Hz route has 83,043).
    lines: Vec<(usize, u64)>,
}

impl DataFile {
    /// Reads a CSV file; comment lines start with `#`, every field must be a finite number.
    /// The file is read twice, streaming: once to count its lines, once into columns of that
    /// length, so a long file costs its columns and nothing more.
    pub fn read(path: &Path) -> Result<Self, DataError> {
        let io = |source| DataError::Io {
            path: path.to_owned(),
            source,
        };
        let open = || std::fs::File::open(path).map(std::io::BufReader::new);
        let rows = count_lines(open().map_err(io)?).map_err(io)?;
        Self::parse_from(path, open().map_err(io)?, rows)
    }

    /// Parses CSV text; `path` is only used to name the source in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Self, DataError> {
        let rows = text.bytes().filter(|&b| b == b'\n').count() + 1;
        Self::parse_from(path, text.as_bytes(), rows)
    }

    /// Parses CSV from `reader` into columns made for `rows` rows at most.
    fn parse_from(path: &Path, reader: impl std::io::Read, rows: usize) -> Result<Self, DataError> {
        let row_err = |line: u64, reason: String| DataError::Row {
            path: path.to_owned(),
            line,
            reason,
        };
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(reader);
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| row_err(1, e.to_string()))?
            .iter()
            .map(str::to_owned)
            .collect();
        // A column twice would be read as one of the two, whichever the map kept.
        if let Some((k, name)) = header
            .iter()
            .enumerate()
            .find(|(k, name)| header[..*k].contains(name))
        {
            return Err(row_err(
                1,
                format!(
                    "column \"{name}\" appears twice (columns {} and {}): which one is meant?",
                    header.iter().position(|h| h == name).map_or(0, |i| i + 1),
                    k + 1
                ),
            ));
        }
        // Not vec![…; n]: a cloned Vec does not keep its capacity.
        let mut data: Vec<Vec<f64>> = (0..header.len())
            .map(|_| Vec::with_capacity(rows))
            .collect();
        let mut lines: Vec<(usize, u64)> = Vec::new();
        let mut record = csv::StringRecord::new();
        for row in 0.. {
            let more = reader.read_record(&mut record).map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                row_err(line, e.to_string())
            })?;
            if !more {
                break;
            }
            let line = record.position().map_or(0, |p| p.line());
            if lines
                .last()
                .is_none_or(|&(r, l)| l + (row - r) as u64 != line)
            {
                lines.push((row, line));
            }
            for (k, field) in record.iter().enumerate() {
                let v: f64 = field.parse().map_err(|_| {
                    row_err(
                        line,
                        format!("column \"{}\": \"{field}\" is not a number", header[k]),
                    )
                })?;
                if !v.is_finite() {
                    return Err(row_err(
                        line,
                        format!("column \"{}\": {v} is not finite", header[k]),
                    ));
                }
                data[k].push(v);
            }
        }
        if data.first().is_none_or(Vec::is_empty) {
            return Err(DataError::Empty {
                path: path.to_owned(),
            });
        }
        let columns = header.iter().cloned().zip(data).collect();
        Ok(Self {
            path: path.to_owned(),
            header,
            columns,
            lines,
        })
    }

    /// The 1-based line in the file of data row `row` (0-based).
    fn line(&self, row: usize) -> u64 {
        let at = self.lines.partition_point(|&(r, _)| r <= row);
        at.checked_sub(1)
            .map_or(0, |k| self.lines[k].1 + (row - self.lines[k].0) as u64)
    }

    /// Takes one column out, for a caller that keeps it (a drive cycle's trace) instead of
    /// copying it; an error as [`DataFile::column`]'s.
    pub fn take_column(&mut self, name: &str) -> Result<Vec<f64>, DataError> {
        self.columns
            .remove(name)
            .ok_or_else(|| self.missing_column(name))
    }

    /// The values of one column, or an error naming the file and the columns it does have.
    pub fn column(&self, name: &str) -> Result<&[f64], DataError> {
        self.columns
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| self.missing_column(name))
    }

    /// The error for a column the file does not have, naming those it does.
    fn missing_column(&self, name: &str) -> DataError {
        DataError::MissingColumn {
            path: self.path.clone(),
            column: name.to_owned(),
            header: self.header.join(", "),
        }
    }

    /// An error at data row `row` (0-based) of `column`, naming the file, the row's 1-based
    /// line in the file and the column by its header name.
    pub fn value_error(
        &self,
        row: usize,
        column: &str,
        reason: impl std::fmt::Display,
    ) -> DataError {
        DataError::Row {
            path: self.path.clone(),
            line: self.line(row),
            reason: format!("column \"{column}\": {reason}"),
        }
    }

    /// Whether the header has `name`.
    pub fn has_column(&self, name: &str) -> bool {
        self.columns.contains_key(name)
    }

    /// Wraps a table-building error so it names this file.
    pub fn table_error(&self, e: impl std::fmt::Display) -> DataError {
        DataError::Table {
            path: self.path.clone(),
            reason: e.to_string(),
        }
    }

    /// The file this table came from.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Lines in `reader` (a last one without its newline counted).
fn count_lines(mut reader: impl std::io::BufRead) -> std::io::Result<usize> {
    let mut lines = 1;
    loop {
        let chunk = reader.fill_buf()?;
        if chunk.is_empty() {
            return Ok(lines);
        }
        lines += chunk.iter().filter(|&&b| b == b'\n').count();
        let n = chunk.len();
        reader.consume(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "# comment\n# more\na,b\n1,2\n3, 4.5\n";

    #[test]
    fn reads_columns_by_name_past_comments() {
        let f = DataFile::parse(Path::new("t.csv"), GOOD).unwrap();
        assert_eq!(f.column("a").unwrap(), &[1.0, 3.0]);
        assert_eq!(f.column("b").unwrap(), &[2.0, 4.5]);
        let e = f.column("c").unwrap_err().to_string();
        assert!(
            e.contains("t.csv") && e.contains("\"c\"") && e.contains("a, b"),
            "{e}"
        );
    }

    #[test]
    fn a_column_named_twice_is_refused() {
        let e = DataFile::parse(Path::new("c.csv"), "time_s,speed_mph,speed_mph\n0,1,2\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("c.csv") && e.contains("\"speed_mph\" appears twice (columns 2 and 3)"),
            "{e}"
        );
    }

    #[test]
    fn bad_rows_name_the_file_line_and_column() {
        let e = DataFile::parse(Path::new("m.csv"), "a,b\n1,2\n3,x\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("m.csv") && e.contains("line 3") && e.contains("\"b\""),
            "{e}"
        );
        let e = DataFile::parse(Path::new("m.csv"), "a,b\n1,2,3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.csv"), "{e}");
        let e = DataFile::parse(Path::new("m.csv"), "a,b\n1,NaN\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not finite"), "{e}");
        assert!(matches!(
            DataFile::parse(Path::new("m.csv"), "a,b\n"),
            Err(DataError::Empty { .. })
        ));
    }

    #[test]
    fn value_errors_give_the_file_line_counting_comments_and_header() {
        let f = DataFile::parse(Path::new("t.csv"), GOOD).unwrap();
        let e = f.value_error(1, "b", "too big").to_string();
        assert_eq!(e, "t.csv: line 5: column \"b\": too big");
    }

    #[test]
    fn a_file_read_streaming_names_each_rows_line_and_gives_up_its_columns() {
        let text = "# c\na,b\n1,2\n3,4\n5,6";
        let path = std::env::temp_dir().join(format!("lookup-{}.csv", std::process::id()));
        std::fs::write(&path, text).unwrap();
        let mut f = DataFile::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        for (row, line) in [(0, 3), (1, 4), (2, 5)] {
            let e = f.value_error(row, "a", "x").to_string();
            assert!(e.ends_with(&format!("line {line}: column \"a\": x")), "{e}");
        }
        assert_eq!(f.take_column("b").unwrap(), [2.0, 4.0, 6.0]);
        assert!(!f.has_column("b"));
        assert!(f.take_column("b").is_err());
        assert_eq!(f.column("a").unwrap(), [1.0, 3.0, 5.0]);
        // A quoted field spanning two lines: the rows after it are a line further down.
        let f = DataFile::parse(Path::new("q.csv"), "a,b\n1,\"2\n\"\n3,4\n5,6\n").unwrap();
        assert_eq!(f.column("b").unwrap(), [2.0, 4.0, 6.0]);
        for (row, line) in [(0, 2), (1, 4), (2, 5)] {
            let e = f.value_error(row, "a", "x").to_string();
            assert!(e.ends_with(&format!("line {line}: column \"a\": x")), "{e}");
        }
    }
}
