//! CSV files for modern loggers and for dumps: one header row, numbers only.
//! One file a job: `format.rs` (the types both directions share), `read.rs`
//! (the reader), `iso8601.rs` (date-time cells), `write.rs` (tables and the
//! dump writer).

mod format;
mod iso8601;
mod read;
mod write;

pub use self::format::{CellKind, CsvColumn, CsvData, CsvFormat, Table};
pub use self::iso8601::parse_iso8601;
pub use self::read::{
    detect_delimiter, parse_column, parse_columns, read_column, read_column_capped,
    read_columns_capped,
};
pub use self::write::{
    push_f64, push_field, push_usize, write_blocks, write_table, DUMP_BLOCK_BYTES,
    PARALLEL_MIN_VALUES,
};
