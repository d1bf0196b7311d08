//! One module per subcommand. Each parses its flags, resolves them into validated library
//! types, calls the library and prints or writes the result.

pub mod calibrate;
pub mod fit;
pub mod moo;
pub mod plots;
pub mod power;
pub mod sim;
pub mod soil;
pub mod study;
pub mod testbed;
pub mod validate;
pub mod wheel;

use rover_io::Format;

/// The error chain on one line: `context: cause: cause`.
pub fn one_line(e: &anyhow::Error) -> String {
    // An error that prints its source (`IoError::InvalidAt`: "path: line: key: {source}")
    // also yields it in the chain; a cause already at the end of the line is not repeated.
    let mut line = String::new();
    for c in e.chain().map(|c| c.to_string()) {
        if line.is_empty() {
            line = c;
        } else if !line.ends_with(&c) {
            line = format!("{line}: {c}");
        }
    }
    line
}

/// `--format table|csv|json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum FormatArg {
    /// Aligned columns for reading.
    #[default]
    Table,
    /// CSV with a header line.
    Csv,
    /// JSON.
    Json,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Table => Format::Table,
            FormatArg::Csv => Format::Csv,
            FormatArg::Json => Format::Json,
        }
    }
}

/// A rayon pool of `threads` workers (all cores when `None`); 0 is refused.
pub fn pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            anyhow::bail!("--threads must be at least 1");
        }
        b = b.num_threads(n);
    }
    Ok(b.build()?)
}
