//! Numeric CSV tables (header + rows) for input and trajectory files, read
//! with the `csv` crate: quoted fields, CRLF, blank lines and a trailing
//! newline are accepted; the delimiter (`,`, `;` or tab) is sniffed from the
//! header line, and a `;`-separated file may use a decimal comma. Cells are
//! parsed only when their column is asked for, so unused columns may hold
//! anything.
use std::fmt;

use crate::fmt::num;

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
    delimiter: u8,
    /// (file line, cells).
    rows: Vec<(usize, Vec<String>)>,
}

/// The delimiter of the header line: the most frequent of `,`, `;` and tab
/// outside quotes (`,` when none occurs).
fn sniff_delimiter(text: &str) -> u8 {
    let head = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    let mut counts = [(b',', 0usize), (b';', 0), (b'\t', 0)];
    let mut quoted = false;
    for b in head.bytes() {
        if b == b'"' {
            quoted = !quoted;
        } else if !quoted {
            for c in counts.iter_mut() {
                if c.0 == b {
                    c.1 += 1;
                }
            }
        }
    }
    // Ties go to the earlier (`,` first); max_by_key keeps the last maximum.
    counts
        .iter()
        .rev()
        .max_by_key(|c| c.1)
        .filter(|c| c.1 > 0)
        .map_or(b',', |c| c.0)
}

impl Table {
    pub fn parse(text: &str) -> Result<Table, CsvError> {
        let delimiter = sniff_delimiter(text);
        let mut reader = csv::ReaderBuilder::new()
            .delimiter(delimiter)
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        // The file line of a record: the crate's position is where the
        // previous record ended, before the line breaks it skips (and its
        // line count is off with CRLF), so skip them here and count.
        let bytes = text.as_bytes();
        let line_of = |p: &csv::Position| {
            let mut start = (p.byte() as usize).min(bytes.len());
            while start < bytes.len() && matches!(bytes[start], b'\r' | b'\n') {
                start += 1;
            }
            bytes[..start].iter().filter(|&&b| b == b'\n').count() + 1
        };
        let mut records = reader.records();
        let bad = |e: csv::Error| {
            let line = e.position().map(line_of);
            CsvError {
                kind: CsvErrorKind::Data,
                line,
                column: None,
                message: format!("not CSV: {e}"),
            }
        };
        // Lines holding only blanks are records of one empty field: skip them.
        let blank = |r: &csv::StringRecord| r.iter().all(|c| c.is_empty());
        let head = loop {
            match records.next() {
                None => return Err(CsvError::general("empty file: no header line")),
                Some(Err(e)) => return Err(bad(e)),
                Some(Ok(r)) if blank(&r) => continue,
                Some(Ok(r)) => break r,
            }
        };
        let header_line = head.position().map_or(1, line_of);
        let header: Vec<String> = head.iter().map(str::to_string).collect();
        for (i, h) in header.iter().enumerate() {
            if h.is_empty() {
                return Err(CsvError::general(format!(
                    "header column {} is empty",
                    i + 1
                )));
            }
            if header[..i].contains(h) {
                return Err(CsvError::at(header_line, h, "duplicate column name"));
            }
        }
        let mut rows = Vec::new();
        for record in records {
            let record = record.map_err(bad)?;
            if blank(&record) {
                continue;
            }
            let line = record.position().map_or(0, line_of);
            if record.len() != header.len() {
                return Err(CsvError {
                    kind: CsvErrorKind::Data,
                    line: Some(line),
                    column: None,
                    message: format!("{} fields, the header has {}", record.len(), header.len()),
                });
            }
            rows.push((line, record.iter().map(str::to_string).collect()));
        }
        if rows.is_empty() {
            return Err(CsvError::general("no data rows after the header"));
        }
        Ok(Table {
            header,
            delimiter,
            rows,
        })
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
                let parsed = cell.parse::<f64>().or_else(|e| {
                    // `;`-separated files often come with a decimal comma.
                    if self.delimiter == b';' && cell.matches(',').count() == 1 {
                        cell.replace(',', ".").parse::<f64>()
                    } else {
                        Err(e)
                    }
                });
                let shown = shorten(cell);
                match parsed {
                    Ok(v) if v.is_finite() => Ok(v),
                    Ok(_) => Err(CsvError::at(
                        *line,
                        name,
                        format!("'{shown}' is not finite"),
                    )),
                    Err(_) => Err(CsvError::at(
                        *line,
                        name,
                        format!("'{shown}' is not a number"),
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
                    format!(
                        "{} does not increase (previous row {})",
                        num(v[i]),
                        num(v[i - 1])
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// A cell for a message: at most 40 characters.
fn shorten(cell: &str) -> String {
    if cell.chars().count() <= 40 {
        cell.to_string()
    } else {
        format!("{}…", cell.chars().take(40).collect::<String>())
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
        assert_eq!(t.line(1), 4);
        let t = Table::parse("a\n1\n\n\n2\n").unwrap();
        assert_eq!((t.line(0), t.line(1)), (2, 5));
    }

    #[test]
    fn semicolons_tabs_and_quotes() {
        let t = Table::parse("\"t\";\"north\"\n0;1,5\n1;\"2.5\"\n").unwrap();
        assert_eq!(t.column("north").unwrap(), vec![1.5, 2.5]);
        let t = Table::parse("t\tnorth\n0\t1\n").unwrap();
        assert_eq!(t.column("north").unwrap(), vec![1.0]);
        let t = Table::parse("\"t\",\"a;b\"\n0,\"x;y\"\n").unwrap();
        assert!(t.has("a;b"));
        // A decimal comma only with `;` separators.
        let t = Table::parse("a,b\n1,2\n").unwrap();
        assert_eq!(t.column("b").unwrap(), vec![2.0]);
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
        // Huge numbers print readably.
        let t = Table::parse("t\n1e300\n1e299\n").unwrap();
        let e = t.require_increasing("t").unwrap_err().to_string();
        assert!(e.contains("1e299") && e.len() < 100, "{e}");
    }
}
