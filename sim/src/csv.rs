//! A small CSV reader for numeric tables (header + rows), enough for input
//! and trajectory files: whitespace around fields, CRLF, blank lines and a
//! trailing newline are accepted. Cells are parsed only when their column is
//! asked for, so unused columns may hold anything.
use std::fmt;

/// What went wrong, with the 1-based file line and the column when known.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvError {
    pub kind: CsvErrorKind,
    pub line: Option<usize>,
    pub column: Option<String>,
    pub message: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsvErrorKind {
    /// The file could not be read.
    Io,
    /// The file was read but its content is unusable.
    Data,
}

impl CsvError {
    pub fn general(message: impl Into<String>) -> CsvError {
        CsvError {
            kind: CsvErrorKind::Data,
            line: None,
            column: None,
            message: message.into(),
        }
    }

    pub fn missing(column: &str, why: &str) -> CsvError {
        CsvError {
            kind: CsvErrorKind::Data,
            line: Some(1),
            column: Some(column.to_string()),
            message: format!("missing column ({why})"),
        }
    }

    pub fn at(line: usize, column: &str, message: impl Into<String>) -> CsvError {
        CsvError {
            kind: CsvErrorKind::Data,
            line: Some(line),
            column: Some(column.to_string()),
            message: message.into(),
        }
    }

    pub fn io(path: &std::path::Path, e: &std::io::Error) -> CsvError {
        CsvError {
            kind: CsvErrorKind::Io,
            line: None,
            column: None,
            message: format!("cannot read {}: {e}", path.display()),
        }
    }
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.line, &self.column) {
            (Some(l), Some(c)) => write!(f, "row {l} (file line), column '{c}': {}", self.message),
            (Some(l), None) => write!(f, "row {l} (file line): {}", self.message),
            (None, Some(c)) => write!(f, "column '{c}': {}", self.message),
            (None, None) => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for CsvError {}

/// A parsed table: header names and the raw cells of each data row.
#[derive(Clone, Debug)]
pub struct Table {
    header: Vec<String>,
    /// (file line, cells).
    rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    pub fn parse(text: &str) -> Result<Table, CsvError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty());
        let Some((_, head)) = lines.next() else {
            return Err(CsvError::general("empty file: no header line"));
        };
        let header: Vec<String> = head.split(',').map(|s| s.trim().to_string()).collect();
        for (i, h) in header.iter().enumerate() {
            if h.is_empty() {
                return Err(CsvError::general(format!(
                    "header column {} is empty",
                    i + 1
                )));
            }
            if header[..i].contains(h) {
                return Err(CsvError::at(1, h, "duplicate column name"));
            }
        }
        let mut rows = Vec::new();
        for (line, l) in lines {
            let cells: Vec<String> = l.split(',').map(|s| s.trim().to_string()).collect();
            if cells.len() != header.len() {
                return Err(CsvError {
                    kind: CsvErrorKind::Data,
                    line: Some(line),
                    column: None,
                    message: format!("{} fields, the header has {}", cells.len(), header.len()),
                });
            }
            rows.push((line, cells));
        }
        if rows.is_empty() {
            return Err(CsvError::general("no data rows after the header"));
        }
        Ok(Table { header, rows })
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    pub fn has(&self, name: &str) -> bool {
        self.header.iter().any(|h| h == name)
    }

    /// File line of data row `i`.
    pub fn line(&self, i: usize) -> usize {
        self.rows[i].0
    }

    /// The finite numbers of column `name`, or an error naming the bad cell.
    pub fn column(&self, name: &str) -> Result<Vec<f64>, CsvError> {
        let Some(j) = self.header.iter().position(|h| h == name) else {
            return Err(CsvError::missing(name, "required"));
        };
        self.rows
            .iter()
            .map(|(line, cells)| {
                let cell = &cells[j];
                match cell.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    Ok(_) => Err(CsvError::at(*line, name, format!("'{cell}' is not finite"))),
                    Err(_) => Err(CsvError::at(
                        *line,
                        name,
                        format!("'{cell}' is not a number"),
                    )),
                }
            })
            .collect()
    }

    /// Checks that column `name` strictly increases.
    pub fn require_increasing(&self, name: &str) -> Result<(), CsvError> {
        let v = self.column(name)?;
        for i in 1..v.len() {
            if v[i] <= v[i - 1] {
                return Err(CsvError::at(
                    self.line(i),
                    name,
                    format!("{} does not increase (previous row {})", v[i], v[i - 1]),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whitespace_crlf_blank_lines_and_any_order() {
        let t = Table::parse(" b , a \r\n 1 , 2.5e0\r\n\r\n3,-4\r\n").unwrap();
        assert_eq!(t.column("a").unwrap(), vec![2.5, -4.0]);
        assert_eq!(t.column("b").unwrap(), vec![1.0, 3.0]);
        assert_eq!(t.len(), 2);
    }

    #[test]
    fn errors_name_row_and_column() {
        assert!(Table::parse("").unwrap_err().to_string().contains("empty"));
        assert!(Table::parse("a,b\n")
            .unwrap_err()
            .to_string()
            .contains("no data"));
        let e = Table::parse("a,b\n1\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        let t = Table::parse("a,b\n1,2\n3,zz\n").unwrap();
        let e = t.column("b").unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (Some(3), Some("b")));
        assert!(e.to_string().contains("row 3") && e.to_string().contains("'b'"));
        let t = Table::parse("a,b\n1,NaN\n").unwrap();
        assert!(t
            .column("b")
            .unwrap_err()
            .to_string()
            .contains("not finite"));
        assert!(t.column("c").unwrap_err().to_string().contains("missing"));
        let t = Table::parse("t\n0\n1\n1\n").unwrap();
        assert_eq!(t.require_increasing("t").unwrap_err().line, Some(4));
        assert!(Table::parse("a,a\n1,2\n").is_err());
        // Unused columns may hold text.
        let t = Table::parse("a,note\n1,hello\n").unwrap();
        assert_eq!(t.column("a").unwrap(), vec![1.0]);
    }
}
