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
    /// The 1-based line in the file of each data row (comments and the header counted).
    lines: Vec<u64>,
}

impl DataFile {
    /// Reads a CSV file; comment lines start with `#`, every field must be a finite number.
    pub fn read(path: &Path) -> Result<Self, DataError> {
        let text = std::fs::read_to_string(path).map_err(|source| DataError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(path, &text)
    }

    /// Parses CSV text; `path` is only used to name the source in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Self, DataError> {
        let row_err = |line: u64, reason: String| DataError::Row {
            path: path.to_owned(),
            line,
            reason,
        };
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| row_err(1, e.to_string()))?
            .iter()
            .map(str::to_owned)
            .collect();
        let mut data: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
        let mut lines = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                row_err(line, e.to_string())
            })?;
            let line = record.position().map_or(0, |p| p.line());
            lines.push(line);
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

    /// The values of one column, or an error naming the file and the columns it does have.
    pub fn column(&self, name: &str) -> Result<&[f64], DataError> {
        self.columns
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| DataError::MissingColumn {
                path: self.path.clone(),
                column: name.to_owned(),
                header: self.header.join(", "),
            })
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
            line: self.lines.get(row).copied().unwrap_or(0),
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
}
