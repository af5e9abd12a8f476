//! Tables in the formats a study reads them in: CSV (the default), Apache Parquet (the `parquet`
//! feature, which the `iwmsim` command enables) and MATLAB `.mat` (Level 5, version 7:
//! compressed, read by MATLAB and `scipy.io.loadmat`).
//!
//! A [`Table`] is read from the CSV text a writer produced (header `name [unit],...`), so every
//! table of iwmsim (a time series, a sweep's results, the paper's tables) converts the same way:
//! a column whose every cell is a number (or empty) is a column of doubles (an empty cell is
//! missing: null in Parquet, NaN in MATLAB), and so is a column with no value at all (a metric a
//! braking sweep does not measure), so that tables of different runs concatenate and average;
//! the columns iwmsim declares as text ([`TEXT_COLUMNS`], e.g. `warnings`) stay text, empty or not,
//! and those it declares as whole numbers ([`INTEGER_COLUMNS`], e.g. `seed`) are 64-bit integers;
//! any other column is text. The CSV is read as RFC 4180 has it: a quoted cell may hold commas,
//! doubled quotes and line breaks.
//!
//! A column's unit is the header's `[unit]`; a header without one (a sweep's `results.csv`) takes
//! the unit of the scenario parameter it names (`manoeuvre.speed_kmh`: km/h) or of its name's
//! suffix (`braking_distance_m`: m, `motor_torque_mean_n_m`: N*m), as iwmsim's metrics carry it.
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
    /// Whole numbers (a column of [`INTEGER_COLUMNS`]); None where the cell was empty.
    Integers(Vec<Option<i64>>),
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

/// The columns iwmsim's writers declare as text: they stay text when every cell is empty (a sweep
/// without a failure or a warning).
pub const TEXT_COLUMNS: &[&str] = &["error", "warnings", "status", "case"];

/// The columns iwmsim's writers declare as whole numbers: a sweep's `seed`, a paper table's
/// `n_seeds`.
pub const INTEGER_COLUMNS: &[&str] = &["seed", "n_seeds"];

/// Unit of a metric by its name's suffix, longest first (iwmsim's metrics carry their unit in
/// their name: docs/MODEL.md).
const SUFFIX_UNITS: &[(&str, &str)] = &[
    ("_per_km_wh", "Wh/km"),
    ("_m_s2", "m/s^2"),
    ("_rad_s", "rad/s"),
    ("_m_s", "m/s"),
    ("_n_m", "N*m"),
    ("_kmh", "km/h"),
    ("_deg", "deg"),
    ("_wh", "Wh"),
    ("_mm", "mm"),
    ("_hz", "Hz"),
    ("_kg", "kg"),
    ("_m", "m"),
    ("_s", "s"),
    ("_n", "N"),
    ("_j", "J"),
    ("_a", "A"),
    ("_w", "W"),
];

/// The unit of a column named `name` whose header has no `[unit]`: the scenario parameter's, or
/// its suffix's ([`SUFFIX_UNITS`]); empty when neither says.
fn implied_unit(name: &str) -> &'static str {
    if let Some(p) = iwmsim_core::param(name) {
        return p.unit;
    }
    if name.contains('.') {
        return "";
    }
    SUFFIX_UNITS.iter().find(|(suffix, _)| name.ends_with(suffix)).map_or("", |(_, unit)| unit)
}

/// The unit of the column or metric `name` for people (`m/s²`, `N·m`; empty when none is
/// known): the implied unit of a header without `[unit]` (module docs), of the last part of a
/// dotted figure name (`linear.sma_rms_m_s2`: m/s²) when it names no scenario parameter.
pub fn display_unit(name: &str) -> String {
    let unit = match (implied_unit(name), name.rsplit_once('.')) {
        ("", Some((_, last))) if iwmsim_core::param(name).is_none() => implied_unit(last),
        (u, _) => u,
    };
    for_people(unit)
}

/// A unit as people write it: `m/s^2` → `m/s²`, `N*m` → `N·m`.
fn for_people(unit: &str) -> String {
    unit.replace("^2", "²").replace('*', "·")
}

/// An axis label for the column `name`: the header as it is when it carries `[unit]`, else the
/// name in words with its unit (`braking_distance_m` → `braking distance [m]`,
/// `sma_rms_m_s2` → `SMA RMS [m/s²]`; a scenario path keeps its name and takes its parameter's
/// unit), `[–]` where no unit is known (a ratio, a slip).
pub fn axis_label(name: &str) -> String {
    let pretty = |u: &str| if u.is_empty() { "–".to_string() } else { for_people(u) };
    if name.contains(" [") {
        return name.to_string();
    }
    if let Some(p) = iwmsim_core::param(name) {
        return format!("{name} [{}]", pretty(p.unit));
    }
    if name.contains('.') {
        return format!("{name} [–]");
    }
    let words = |n: &str| -> String {
        n.split('_')
            .map(|w| if ["sma", "rs", "td", "rms", "uemf", "abs"].contains(&w) { w.to_uppercase() } else { w.to_string() })
            .collect::<Vec<_>>()
            .join(" ")
    };
    match SUFFIX_UNITS.iter().find(|(suffix, _)| name.ends_with(suffix) && name.len() > suffix.len()) {
        Some((suffix, unit)) => format!("{} [{}]", words(&name[..name.len() - suffix.len()]), pretty(unit)),
        None => format!("{} [–]", words(name)),
    }
}

/// The records of CSV text (RFC 4180): cells split on commas outside double quotes, unquoted
/// (`""` inside quotes is one quote), records split on line breaks outside quotes (`\r\n` or
/// `\n`); blank lines are skipped. Each record comes with the line it starts on.
fn records(text: &str) -> Result<Vec<(usize, Vec<String>)>> {
    let mut out = Vec::new();
    let (mut cells, mut cell, mut quoted, mut line, mut start) = (Vec::new(), String::new(), false, 1, 1);
    let mut blank = true;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            '"' => {
                quoted = !quoted;
                blank = false;
            }
            ',' if !quoted => {
                cells.push(std::mem::take(&mut cell));
                blank = false;
            }
            '\r' if !quoted && chars.peek() == Some(&'\n') => {}
            '\n' if !quoted => {
                if !blank {
                    cells.push(std::mem::take(&mut cell));
                    out.push((start, std::mem::take(&mut cells)));
                }
                line += 1;
                start = line;
                blank = true;
            }
            c => {
                if c == '\n' {
                    line += 1;
                }
                cell.push(c);
                blank = false;
            }
        }
    }
    if quoted {
        return Err(Error::Input(format!("table line {start}: a quoted cell is not closed")));
    }
    if !blank {
        cells.push(cell);
        out.push((start, cells));
    }
    Ok(out)
}

impl Table {
    /// The table of CSV text with a header line (module docs: how the columns are typed).
    pub fn from_csv(text: &str) -> Result<Self> {
        let mut records = records(text)?.into_iter();
        let (_, headers) = records.next().ok_or_else(|| Error::Input("the table is empty".into()))?;
        let mut cells: Vec<Vec<String>> = vec![Vec::new(); headers.len()];
        for (line, values) in records {
            if values.len() != headers.len() {
                return Err(Error::Input(format!("table line {line}: {} cells for {} columns", values.len(), headers.len())));
            }
            for (c, v) in cells.iter_mut().zip(values) {
                c.push(v);
            }
        }
        let columns = headers
            .iter()
            .zip(cells)
            .map(|(h, c)| {
                let name = h.split_once(" [").map_or(h.as_str(), |(n, _)| n);
                if TEXT_COLUMNS.contains(&name) {
                    return Values::Text(c);
                }
                if INTEGER_COLUMNS.contains(&name) {
                    let whole: Option<Vec<Option<i64>>> =
                        c.iter().map(|v| if v.is_empty() { Some(None) } else { v.parse::<i64>().ok().map(Some) }).collect();
                    if let Some(w) = whole {
                        return Values::Integers(w);
                    }
                }
                let numbers: Option<Vec<Option<f64>>> =
                    c.iter().map(|v| if v.is_empty() { Some(None) } else { v.parse::<f64>().ok().map(Some) }).collect();
                match numbers {
                    Some(n) => Values::Numbers(n),
                    None => Values::Text(c),
                }
            })
            .collect();
        Ok(Self { headers, columns })
    }

    /// Rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| match c {
            Values::Numbers(v) => v.len(),
            Values::Integers(v) => v.len(),
            Values::Text(v) => v.len(),
        })
    }

    /// The name of column `k` without its unit, and the unit (the header's, or the one its name
    /// implies: module docs).
    pub fn name_and_unit(&self, k: usize) -> (&str, &str) {
        let h = &self.headers[k];
        h.split_once(" [").map_or((h.as_str(), implied_unit(h)), |(n, u)| (n, u.trim_end_matches(']')))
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
                // MATLAB's integers have no missing value: a column with a gap is doubles (NaN).
                Values::Integers(v) => match v.iter().copied().collect::<Option<Vec<i64>>>() {
                    Some(whole) => mat::int64_column("", &whole),
                    None => mat::double_column("", &v.iter().map(|x| x.map_or(f64::NAN, |x| x as f64)).collect::<Vec<_>>()),
                },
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
    const MI_INT64: u32 = 12;
    const MI_MATRIX: u32 = 14;
    const MI_COMPRESSED: u32 = 15;
    const MX_CELL: u32 = 1;
    const MX_STRUCT: u32 = 2;
    const MX_CHAR: u32 = 4;
    const MX_DOUBLE: u32 = 6;
    const MX_INT64: u32 = 14;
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

    pub fn int64_column(name: &str, v: &[i64]) -> Vec<u8> {
        let data: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        matrix(MX_INT64, &[v.len() as u32, 1], name, &element(MI_INT64, &data))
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
    use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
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
                Values::Integers(_) => Type::primitive_type_builder(h, PhysicalType::INT64).with_repetition(Repetition::OPTIONAL),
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
                Values::Integers(v) => {
                    let present: Vec<i64> = v.iter().flatten().copied().collect();
                    let def: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                    col.typed::<Int64Type>().write_batch(&present, Some(&def), None).map_err(err)?;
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
            .map(|c| match c.physical_type() {
                PhysicalType::DOUBLE => Values::Numbers(Vec::new()),
                PhysicalType::INT64 => Values::Integers(Vec::new()),
                _ => Values::Text(Vec::new()),
            })
            .collect();
        for row in reader.get_row_iter(None).map_err(rerr)? {
            let row = row.map_err(rerr)?;
            for (k, (_, field)) in row.get_column_iter().enumerate() {
                match (&mut columns[k], field) {
                    (Values::Numbers(v), Field::Double(x)) => v.push(Some(*x)),
                    (Values::Numbers(v), Field::Null) => v.push(None),
                    (Values::Integers(v), Field::Long(x)) => v.push(Some(*x)),
                    (Values::Integers(v), Field::Null) => v.push(None),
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
        Table::from_csv("t [s],v [m/s],status,note,seed,peak_spin,warnings\n0,1.5,ok,\"a, quoted\",1,,\n0.001,,failed,x,2,,\n").unwrap()
    }

    /// Axis labels name the quantity and its unit, never the raw column name alone.
    #[test]
    fn axis_labels_are_words_with_units() {
        assert_eq!(axis_label("braking_distance_m"), "braking distance [m]");
        assert_eq!(axis_label("sma_rms_m_s2"), "SMA RMS [m/s²]");
        assert_eq!(axis_label("motor_torque_mean_n_m"), "motor torque mean [N·m]");
        assert_eq!(axis_label("energy_per_km_wh"), "energy [Wh/km]");
        assert_eq!(axis_label("braking_distance_ratio"), "braking distance ratio [–]");
        assert_eq!(axis_label("manoeuvre.speed_kmh"), "manoeuvre.speed_kmh [km/h]");
        assert_eq!(axis_label("v [m/s]"), "v [m/s]");
        assert_eq!(display_unit("linear.sma_rms_m_s2"), "m/s²");
        assert_eq!(display_unit("suspension.dvas.k_d"), "N/m");
        assert_eq!(display_unit("motor_efficiency"), "");
    }

    #[test]
    fn csv_text_becomes_typed_columns() {
        let t = sample();
        assert_eq!(t.columns[0], Values::Numbers(vec![Some(0.0), Some(0.001)]));
        assert_eq!(t.columns[1], Values::Numbers(vec![Some(1.5), None]));
        assert_eq!(t.columns[2], Values::Text(vec!["ok".into(), "failed".into()]));
        assert_eq!(t.columns[3], Values::Text(vec!["a, quoted".into(), "x".into()]));
        assert_eq!(t.columns[4], Values::Integers(vec![Some(1), Some(2)]), "a declared whole-number column");
        assert_eq!(t.columns[5], Values::Numbers(vec![None, None]), "a column with no value is numbers, all missing");
        assert_eq!(t.columns[6], Values::Text(vec![String::new(), String::new()]), "a declared text column stays text");
        assert_eq!(t.name_and_unit(1), ("v", "m/s"));
        let e = Table::from_csv("a,b\n1\n").unwrap_err().to_string();
        assert!(e.contains("line 2: 1 cells for 2 columns"), "{e}");
    }

    /// RFC 4180: a quoted cell holds line breaks and doubled quotes; CRLF ends a record; the
    /// line numbers of errors count the physical lines.
    #[test]
    fn quoted_line_breaks_and_crlf_are_read_as_rfc_4180_has_them() {
        let t = Table::from_csv("case,error\r\nc1,\"two\nlines, \"\"quoted\"\"\"\r\nc2,\r\n").unwrap();
        assert_eq!(t.columns[1], Values::Text(vec!["two\nlines, \"quoted\"".into(), String::new()]));
        assert_eq!(t.rows(), 2);
        let e = Table::from_csv("a,b\n1,\"2\n3\n4,5,6\n").unwrap_err().to_string();
        assert!(e.contains("not closed"), "{e}");
        let e = Table::from_csv("a,b\n1,\"2\n3\"\n4,5,6\n").unwrap_err().to_string();
        assert!(e.contains("line 4: 3 cells"), "{e}");
    }

    /// A header without `[unit]` takes the parameter's or the metric name's unit.
    #[test]
    fn a_sweep_header_implies_its_units() {
        let t = Table::from_csv(
            "case,manoeuvre.speed_kmh,quarter_car.k_s,motor.eccentricity.static_x,braking_distance_m,motor_torque_mean_n_m,sma_rms_m_s2,peak_slip\nc1,20,1,0,1,1,1,0.1\n",
        )
        .unwrap();
        let units: Vec<&str> = (0..t.headers.len()).map(|k| t.name_and_unit(k).1).collect();
        assert_eq!(units, ["", "km/h", "N/m", "-", "m", "N*m", "m/s^2", ""]);
    }

    #[test]
    fn a_mat_file_has_the_level_5_header_and_compressed_variables() {
        let bytes = sample().to_mat("timeseries").unwrap();
        assert_eq!(&bytes[..10], b"MATLAB 5.0");
        assert_eq!(&bytes[124..128], &[0x00, 0x01, b'I', b'M']);
        assert_eq!(u32::from_le_bytes(bytes[128..132].try_into().unwrap()), 15, "miCOMPRESSED");
        assert_eq!(mat::identifier("1st col [x]"), "x1st_col__x_");
        // The whole-number column is an int64 array (class 14) with int64 data (type 12).
        let column = mat::int64_column("", &[1, 2]);
        assert_eq!(u32::from_le_bytes(column[16..20].try_into().unwrap()), 14, "mxINT64_CLASS");
        assert_eq!(column[column.len() - 24..column.len() - 20], 12u32.to_le_bytes(), "miINT64");
    }

    #[cfg(feature = "parquet")]
    #[test]
    fn a_parquet_file_reads_back_to_its_table() {
        let t = sample();
        assert_eq!(read_parquet(t.to_parquet().unwrap()).unwrap(), t);
    }
}
