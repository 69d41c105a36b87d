//! A table of results, one row per case (a sweep's `results.csv` and
//! `results.parquet`): typed columns, written as CSV text or as a Parquet
//! file (the columnar format pandas, polars, Arrow and R read directly).

use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

/// A column's cells.
#[derive(Debug, Clone, PartialEq)]
pub enum Cells {
    /// Numbers; `None` is a missing value (empty in CSV, null in Parquet),
    /// never NaN.
    Float(Vec<Option<f64>>),
    /// Whole numbers.
    Int(Vec<i64>),
    /// Text.
    Text(Vec<String>),
}

impl Cells {
    fn len(&self) -> usize {
        match self {
            Cells::Float(v) => v.len(),
            Cells::Int(v) => v.len(),
            Cells::Text(v) => v.len(),
        }
    }

    fn cell(&self, row: usize) -> String {
        match self {
            // `{:?}` prints the shortest decimal that reads back to the same bits,
            // with an exponent for very large and small numbers.
            Cells::Float(v) => v[row].map_or(String::new(), |x| format!("{x:?}")),
            Cells::Int(v) => v[row].to_string(),
            Cells::Text(v) => v[row].clone(),
        }
    }
}

/// A named column.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Header.
    pub name: String,
    /// Cells, one per row.
    pub cells: Cells,
}

/// Columns of equal length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// The columns, in order.
    pub columns: Vec<Column>,
}

impl Table {
    /// Rows (0 without columns).
    #[must_use]
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.cells.len())
    }

    /// Adds a column; it must have as many cells as the others.
    pub fn push(&mut self, name: impl Into<String>, cells: Cells) {
        assert!(
            self.columns.is_empty() || cells.len() == self.rows(),
            "a table's columns have equal length"
        );
        self.columns.push(Column {
            name: name.into(),
            cells,
        });
    }

    /// Every row's cells as text, as the CSV writes them.
    #[must_use]
    pub fn text_rows(&self) -> Vec<Vec<String>> {
        (0..self.rows())
            .map(|r| self.columns.iter().map(|c| c.cells.cell(r)).collect())
            .collect()
    }

    /// The table as CSV (a header row, then one row per case; text quoted
    /// where it needs to be).
    #[must_use]
    pub fn csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        let header: Vec<&str> = self.columns.iter().map(|c| c.name.as_str()).collect();
        w.write_record(&header).expect("writing to memory");
        for r in 0..self.rows() {
            w.write_record(self.columns.iter().map(|c| c.cells.cell(r)))
                .expect("writing to memory");
        }
        String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8 cells")
    }

    /// The table as a Parquet file: one row group, numbers as (nullable)
    /// doubles, whole numbers as 64-bit integers, text as UTF-8 strings.
    pub fn parquet(&self) -> Result<Vec<u8>, parquet::errors::ParquetError> {
        let fields = self
            .columns
            .iter()
            .map(|c| {
                let b = match c.cells {
                    Cells::Float(_) => Type::primitive_type_builder(&c.name, Physical::DOUBLE)
                        .with_repetition(Repetition::OPTIONAL),
                    Cells::Int(_) => Type::primitive_type_builder(&c.name, Physical::INT64)
                        .with_repetition(Repetition::REQUIRED),
                    Cells::Text(_) => Type::primitive_type_builder(&c.name, Physical::BYTE_ARRAY)
                        .with_repetition(Repetition::REQUIRED)
                        .with_logical_type(Some(LogicalType::String)),
                };
                b.build().map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let schema = Type::group_type_builder("results")
            .with_fields(fields)
            .build()?;
        let props = WriterProperties::builder()
            .set_created_by(format!("wingbeat {}", env!("CARGO_PKG_VERSION")))
            .build();
        let mut out = Vec::new();
        let mut w = SerializedFileWriter::new(&mut out, Arc::new(schema), Arc::new(props))?;
        let mut group = w.next_row_group()?;
        for c in &self.columns {
            let mut col = group.next_column()?.expect("a column per field");
            match &c.cells {
                Cells::Float(v) => {
                    let values: Vec<f64> = v.iter().flatten().copied().collect();
                    let defined: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                    col.typed::<DoubleType>()
                        .write_batch(&values, Some(&defined), None)?;
                }
                Cells::Int(v) => {
                    col.typed::<Int64Type>().write_batch(v, None, None)?;
                }
                Cells::Text(v) => {
                    let values: Vec<ByteArray> =
                        v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                    col.typed::<ByteArrayType>()
                        .write_batch(&values, None, None)?;
                }
            }
            col.close()?;
        }
        group.close()?;
        w.close()?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;

    fn table() -> Table {
        let mut t = Table::default();
        t.push(
            "flight.velocity_m_s[0]",
            Cells::Float(vec![Some(4.36), Some(0.1 + 0.2)]),
        );
        t.push("lift_ratio", Cells::Float(vec![Some(0.8), None]));
        t.push(
            "status",
            Cells::Text(vec!["ok".into(), "error: a, \"b\"".into()]),
        );
        t.push("case_id", Cells::Int(vec![0, 1]));
        t
    }

    #[test]
    fn csv_reads_back_to_the_same_bits_and_quotes_text() {
        let text = table().csv();
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        assert_eq!(rows[1][0].parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(&rows[1][1], "");
        assert_eq!(&rows[1][2], "error: a, \"b\"");
        assert_eq!(&r.headers().unwrap()[0], "flight.velocity_m_s[0]");
    }

    #[test]
    fn parquet_reads_back_with_nulls_and_names() {
        let bytes = table().parquet().unwrap();
        let reader = SerializedFileReader::new(bytes::Bytes::from(bytes)).unwrap();
        let rows: Vec<_> = reader
            .get_row_iter(None)
            .unwrap()
            .map(Result::unwrap)
            .collect();
        assert_eq!(rows.len(), 2);
        let cols: Vec<(String, Field)> = rows[1]
            .get_column_iter()
            .map(|(n, f)| (n.clone(), f.clone()))
            .collect();
        assert_eq!(
            cols[0],
            ("flight.velocity_m_s[0]".into(), Field::Double(0.1 + 0.2))
        );
        assert_eq!(cols[1], ("lift_ratio".into(), Field::Null));
        assert_eq!(cols[2].1, Field::Str("error: a, \"b\"".into()));
        assert_eq!(cols[3].1, Field::Long(1));
    }
}
