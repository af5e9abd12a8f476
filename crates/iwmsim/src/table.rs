//! Tables in the formats a study reads them in: CSV (the default), Apache Parquet (the `parquet`
//! feature, which the `iwmsim` command enables) and MATLAB `.mat` (Level 5, version 7:
//! compressed, read by MATLAB and `scipy.io.loadmat`).
//!
//! A [`Table`] is read from the CSV text a writer produced (header `name [unit],...`), so every
//! table of iwmsim (a time series, a sweep's results, the paper's tables) converts the same way:
//! a column whose every cell is a number (or empty) is a column of doubles (an empty cell is
//! missing: null in Parquet, NaN in MATLAB); any other is text.
//!
//! - Parquet: one row group, uncompressed; the column names are the CSV header's (`v [m/s]`)
//!   and the units are also in the file's key-value metadata `iwmsim.units` (JSON, name → unit).
//! - MATLAB: the table is a struct of column vectors, one field per column named without its
//!   unit (made a valid MATLAB name), text columns as cell arrays of char; a second struct
//!   `<name>_units` holds each field's unit as text.

use std::io::Write as _;

use crate::error::{Error, Result};

/// One column.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Numbers; None where the cell was empty.
    Numbers(Vec<Option<f64>>),
    /// Text.
    Text(Vec<String>),
}

/// A table: named columns with units, all of one length.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names (the CSV header's cells, unit included).
    pub headers: Vec<String>,
    /// The columns.
    pub columns: Vec<Values>,
}

/// The file format of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Comma-separated text (the default).
    #[default]
    Csv,
    /// Apache Parquet.
    Parquet,
    /// MATLAB Level 5 MAT-file, version 7.
    Mat,
}

impl Format {
    /// Parses `csv`, `parquet` or `mat`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "csv" => Ok(Format::Csv),
            "parquet" => Ok(Format::Parquet),
            "mat" => Ok(Format::Mat),
            other => Err(Error::Input(format!("--format `{other}`: expected csv, parquet or mat"))),
        }
    }

    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Parquet => "parquet",
            Format::Mat => "mat",
        }
    }
}

/// Writes the CSV table at `csv` again in `format` beside it (same name, the format's extension),
/// naming its MATLAB variable after the file; returns the file written (None for CSV).
pub fn convert_csv(csv: &std::path::Path, format: Format) -> Result<Option<std::path::PathBuf>> {
    if format == Format::Csv {
        return Ok(None);
    }
    let text = std::fs::read_to_string(csv).map_err(|e| Error::Input(format!("cannot read {}: {e}", csv.display())))?;
    let table = Table::from_csv(&text).map_err(|e| Error::Input(format!("{}: {e}", csv.display())))?;
    let stem = csv.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "table".into());
    let dest = csv.with_extension(format.extension());
    crate::write::write_atomic(&dest, &table.to_bytes(format, &stem)?)?;
    Ok(Some(dest))
}

/// Writes every CSV table in `dir` again in `format` (see [`convert_csv`]); returns the files.
pub fn convert_dir(dir: &std::path::Path, format: Format) -> Result<Vec<std::path::PathBuf>> {
    let mut csvs: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| Error::Input(format!("cannot list {}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    csvs.sort();
    let mut out = Vec::new();
    for c in csvs {
        out.extend(convert_csv(&c, format)?);
    }
    Ok(out)
}

/// Splits one CSV line on commas outside double quotes, unquoting.
fn split_csv(line: &str) -> Vec<String> {
    let (mut cells, mut cell, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(std::mem::take(&mut cell)),
            c => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

impl Table {
    /// The table of CSV text with a header line.
    pub fn from_csv(text: &str) -> Result<Self> {
        let mut lines = text.lines().filter(|l| !l.is_empty());
        let headers = split_csv(lines.next().ok_or_else(|| Error::Input("the table is empty".into()))?);
        let mut cells: Vec<Vec<String>> = vec![Vec::new(); headers.len()];
        for (row, line) in lines.enumerate() {
            let values = split_csv(line);
            if values.len() != headers.len() {
                return Err(Error::Input(format!("table row {}: {} cells for {} columns", row + 2, values.len(), headers.len())));
            }
            for (c, v) in cells.iter_mut().zip(values) {
                c.push(v);
            }
        }
        let columns = cells
            .into_iter()
            .map(|c| {
                let numbers: Option<Vec<Option<f64>>> =
                    c.iter().map(|v| if v.is_empty() { Some(None) } else { v.parse::<f64>().ok().map(Some) }).collect();
                match numbers {
                    Some(n) if c.iter().any(|v| !v.is_empty()) || c.is_empty() => Values::Numbers(n),
                    _ => Values::Text(c),
                }
            })
            .collect();
        Ok(Self { headers, columns })
    }

    /// Rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| match c {
            Values::Numbers(v) => v.len(),
            Values::Text(v) => v.len(),
        })
    }

    /// The name of column `k` without its unit, and the unit.
    pub fn name_and_unit(&self, k: usize) -> (&str, &str) {
        let h = &self.headers[k];
        h.split_once(" [").map_or((h.as_str(), ""), |(n, u)| (n, u.trim_end_matches(']')))
    }

    /// The table in `format`, as the bytes of a file; `name` names a MATLAB variable.
    pub fn to_bytes(&self, format: Format, name: &str) -> Result<Vec<u8>> {
        match format {
            Format::Csv => Err(Error::Input("a table is written as CSV by its writer".into())),
            Format::Parquet => self.to_parquet(),
            Format::Mat => self.to_mat(name),
        }
    }

    /// The table as a Parquet file.
    #[cfg(feature = "parquet")]
    pub fn to_parquet(&self) -> Result<Vec<u8>> {
        parquet_io::write(self)
    }

    /// Without the `parquet` feature: an error that says how to get it.
    #[cfg(not(feature = "parquet"))]
    pub fn to_parquet(&self) -> Result<Vec<u8>> {
        Err(Error::Input(
            "this build of iwmsim has no Parquet support: build with the `parquet` feature (the iwmsim command has it)".into(),
        ))
    }

    /// The table as a MATLAB Level 5 MAT-file (version 7, compressed): a struct `name` of
    /// columns and a struct `<name>_units`.
    pub fn to_mat(&self, name: &str) -> Result<Vec<u8>> {
        let var = mat::identifier(name);
        let mut fields = Vec::new();
        for k in 0..self.headers.len() {
            let base = mat::identifier(self.name_and_unit(k).0);
            // Unique field names: a repeat gets a suffix.
            let mut f = base.clone();
            let mut n = 2;
            while fields.contains(&f) {
                f = format!("{}_{n}", &base[..base.len().min(58)]);
                n += 1;
            }
            fields.push(f);
        }
        let values: Vec<Vec<u8>> = self
            .columns
            .iter()
            .map(|c| match c {
                Values::Numbers(v) => mat::double_column("", &v.iter().map(|x| x.unwrap_or(f64::NAN)).collect::<Vec<_>>()),
                Values::Text(v) => mat::cell_column("", v),
            })
            .collect();
        let units: Vec<Vec<u8>> = (0..self.headers.len()).map(|k| mat::char_row("", self.name_and_unit(k).1)).collect();
        let mut out = mat::header();
        out.extend(mat::compressed(&mat::structure(&var, &fields, &values))?);
        out.extend(mat::compressed(&mat::structure(&format!("{var}_units"), &fields, &units))?);
        Ok(out)
    }
}

/// The Level 5 MAT-file format (MathWorks, "MAT-File Format", version 7 without HDF5).
mod mat {
    use super::*;

    const MI_INT8: u32 = 1;
    const MI_UINT16: u32 = 4;
    const MI_INT32: u32 = 5;
    const MI_UINT32: u32 = 6;
    const MI_DOUBLE: u32 = 9;
    const MI_MATRIX: u32 = 14;
    const MI_COMPRESSED: u32 = 15;
    const MX_CELL: u32 = 1;
    const MX_STRUCT: u32 = 2;
    const MX_CHAR: u32 = 4;
    const MX_DOUBLE: u32 = 6;
    /// The longest field name plus its terminating NUL.
    const NAME_LEN: usize = 64;

    /// A valid MATLAB name: letters, digits and `_`, starting with a letter, at most 63.
    pub fn identifier(s: &str) -> String {
        let mut out: String = s.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
        if !out.starts_with(|c: char| c.is_ascii_alphabetic()) {
            out.insert(0, 'x');
        }
        out.truncate(NAME_LEN - 1);
        out
    }

    pub fn header() -> Vec<u8> {
        let text = format!("MATLAB 5.0 MAT-file, written by iwmsim {}", env!("CARGO_PKG_VERSION"));
        let mut h = text.into_bytes();
        h.resize(116, b' ');
        h.extend([0u8; 8]); // no subsystem data
        h.extend(0x0100u16.to_le_bytes());
        h.extend(b"IM");
        h
    }

    /// One data element: tag and data padded to 8 bytes.
    fn element(kind: u32, data: &[u8]) -> Vec<u8> {
        let mut e = Vec::with_capacity(8 + data.len() + 7);
        e.extend(kind.to_le_bytes());
        e.extend((data.len() as u32).to_le_bytes());
        e.extend(data);
        e.resize(e.len().div_ceil(8) * 8, 0);
        e
    }

    fn matrix(class: u32, dims: &[u32], name: &str, body: &[u8]) -> Vec<u8> {
        let mut m = element(MI_UINT32, &[class.to_le_bytes(), 0u32.to_le_bytes()].concat());
        m.extend(element(MI_INT32, &dims.iter().flat_map(|d| d.to_le_bytes()).collect::<Vec<_>>()));
        m.extend(element(MI_INT8, name.as_bytes()));
        m.extend(body);
        element(MI_MATRIX, &m)
    }

    pub fn double_column(name: &str, v: &[f64]) -> Vec<u8> {
        let data: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        matrix(MX_DOUBLE, &[v.len() as u32, 1], name, &element(MI_DOUBLE, &data))
    }

    pub fn char_row(name: &str, s: &str) -> Vec<u8> {
        let units: Vec<u16> = s.encode_utf16().collect();
        let data: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
        matrix(MX_CHAR, &[1, units.len() as u32], name, &element(MI_UINT16, &data))
    }

    pub fn cell_column(name: &str, v: &[String]) -> Vec<u8> {
        let body: Vec<u8> = v.iter().flat_map(|s| char_row("", s)).collect();
        matrix(MX_CELL, &[v.len() as u32, 1], name, &body)
    }

    /// A 1×1 struct of `fields` with `values` (each a whole miMATRIX element).
    pub fn structure(name: &str, fields: &[String], values: &[Vec<u8>]) -> Vec<u8> {
        // The field-name length as a small data element: type and size in the first word.
        let mut body = Vec::new();
        body.extend(((4u32 << 16) | MI_INT32).to_le_bytes());
        body.extend((NAME_LEN as u32).to_le_bytes());
        let mut names = Vec::with_capacity(fields.len() * NAME_LEN);
        for f in fields {
            let mut n = f.as_bytes().to_vec();
            n.resize(NAME_LEN, 0);
            names.extend(n);
        }
        body.extend(element(MI_INT8, &names));
        for v in values {
            body.extend(v);
        }
        matrix(MX_STRUCT, &[1, 1], name, &body)
    }

    /// A variable compressed (zlib): what makes a version-7 file.
    pub fn compressed(element_bytes: &[u8]) -> Result<Vec<u8>> {
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(element_bytes).map_err(|e| Error::Input(format!("cannot compress a MAT-file variable: {e}")))?;
        let data = z.finish().map_err(|e| Error::Input(format!("cannot compress a MAT-file variable: {e}")))?;
        // A compressed element is not padded.
        let mut out = Vec::with_capacity(8 + data.len());
        out.extend(MI_COMPRESSED.to_le_bytes());
        out.extend((data.len() as u32).to_le_bytes());
        out.extend(data);
        Ok(out)
    }
}

#[cfg(feature = "parquet")]
mod parquet_io {
    use std::sync::Arc;

    use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
    use parquet::data_type::{ByteArray, ByteArrayType, DoubleType};
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::SerializedFileWriter;
    use parquet::schema::types::Type;

    use super::*;

    fn err(e: parquet::errors::ParquetError) -> Error {
        Error::Input(format!("cannot write the Parquet file: {e}"))
    }

    pub fn write(t: &Table) -> Result<Vec<u8>> {
        let mut fields = Vec::new();
        for (h, c) in t.headers.iter().zip(&t.columns) {
            let f = match c {
                Values::Numbers(_) => Type::primitive_type_builder(h, PhysicalType::DOUBLE).with_repetition(Repetition::OPTIONAL),
                Values::Text(_) => Type::primitive_type_builder(h, PhysicalType::BYTE_ARRAY)
                    .with_repetition(Repetition::REQUIRED)
                    .with_logical_type(Some(LogicalType::String)),
            };
            fields.push(Arc::new(f.build().map_err(err)?));
        }
        let schema = Arc::new(Type::group_type_builder("table").with_fields(fields).build().map_err(err)?);
        let units: serde_json::Map<String, serde_json::Value> =
            (0..t.headers.len()).map(|k| (t.headers[k].clone(), serde_json::Value::String(t.name_and_unit(k).1.to_string()))).collect();
        let props = WriterProperties::builder()
            .set_created_by(format!("iwmsim {}", env!("CARGO_PKG_VERSION")))
            .set_key_value_metadata(Some(vec![KeyValue::new("iwmsim.units".to_string(), serde_json::Value::Object(units).to_string())]))
            .build();
        let mut out = Vec::new();
        let mut w = SerializedFileWriter::new(&mut out, schema, Arc::new(props)).map_err(err)?;
        let mut rg = w.next_row_group().map_err(err)?;
        let mut k = 0;
        while let Some(mut col) = rg.next_column().map_err(err)? {
            match &t.columns[k] {
                Values::Numbers(v) => {
                    let present: Vec<f64> = v.iter().flatten().copied().collect();
                    let def: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                    col.typed::<DoubleType>().write_batch(&present, Some(&def), None).map_err(err)?;
                }
                Values::Text(v) => {
                    let bytes: Vec<ByteArray> = v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                    col.typed::<ByteArrayType>().write_batch(&bytes, None, None).map_err(err)?;
                }
            }
            col.close().map_err(err)?;
            k += 1;
        }
        rg.close().map_err(err)?;
        w.close().map_err(err)?;
        Ok(out)
    }

    /// Reads a Parquet file written by [`write`] back into a table (for the tests and readers).
    pub fn read(bytes: Vec<u8>) -> Result<Table> {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        use parquet::record::Field;
        let rerr = |e: parquet::errors::ParquetError| Error::Input(format!("cannot read the Parquet file: {e}"));
        let reader = SerializedFileReader::new(bytes::Bytes::from(bytes)).map_err(rerr)?;
        let schema = reader.metadata().file_metadata().schema_descr();
        let headers: Vec<String> = schema.columns().iter().map(|c| c.name().to_string()).collect();
        let mut columns: Vec<Values> = schema
            .columns()
            .iter()
            .map(|c| if c.physical_type() == PhysicalType::DOUBLE { Values::Numbers(Vec::new()) } else { Values::Text(Vec::new()) })
            .collect();
        for row in reader.get_row_iter(None).map_err(rerr)? {
            let row = row.map_err(rerr)?;
            for (k, (_, field)) in row.get_column_iter().enumerate() {
                match (&mut columns[k], field) {
                    (Values::Numbers(v), Field::Double(x)) => v.push(Some(*x)),
                    (Values::Numbers(v), Field::Null) => v.push(None),
                    (Values::Text(v), Field::Str(s)) => v.push(s.clone()),
                    (_, other) => return Err(Error::Input(format!("unexpected Parquet value {other:?} in column `{}`", headers[k]))),
                }
            }
        }
        Ok(Table { headers, columns })
    }
}

#[cfg(feature = "parquet")]
pub use parquet_io::read as read_parquet;

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        Table::from_csv("t [s],v [m/s],status,note\n0,1.5,ok,\"a, quoted\"\n0.001,,failed,x\n").unwrap()
    }

    #[test]
    fn csv_text_becomes_typed_columns() {
        let t = sample();
        assert_eq!(t.columns[0], Values::Numbers(vec![Some(0.0), Some(0.001)]));
        assert_eq!(t.columns[1], Values::Numbers(vec![Some(1.5), None]));
        assert_eq!(t.columns[2], Values::Text(vec!["ok".into(), "failed".into()]));
        assert_eq!(t.columns[3], Values::Text(vec!["a, quoted".into(), "x".into()]));
        assert_eq!(t.name_and_unit(1), ("v", "m/s"));
        assert!(Table::from_csv("a,b\n1\n").is_err());
    }

    #[test]
    fn a_mat_file_has_the_level_5_header_and_compressed_variables() {
        let bytes = sample().to_mat("timeseries").unwrap();
        assert_eq!(&bytes[..10], b"MATLAB 5.0");
        assert_eq!(&bytes[124..128], &[0x00, 0x01, b'I', b'M']);
        assert_eq!(u32::from_le_bytes(bytes[128..132].try_into().unwrap()), 15, "miCOMPRESSED");
        assert_eq!(mat::identifier("1st col [x]"), "x1st_col__x_");
    }

    #[cfg(feature = "parquet")]
    #[test]
    fn a_parquet_file_reads_back_to_its_table() {
        let t = sample();
        assert_eq!(read_parquet(t.to_parquet().unwrap()).unwrap(), t);
    }
}
