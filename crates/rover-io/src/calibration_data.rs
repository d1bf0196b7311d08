//! Single-wheel test data for calibration (CSV), and the calibrated model file (TOML).
//!
//! CSV columns, with a header: `radius_m,width_m,grousers,grouser_height_m,load_n,slip,
//! sinkage_m,drawbar_pull_n,torque_nm`. The three measurement columns may have empty cells
//! where a quantity was not measured; every row needs at least one measurement. Optional
//! columns: `grouser_thickness_m` (lug thickness of the wheel), `sinkage_kind` (`tip`, the
//! deepest point, or `rim`, the rim between the lugs; default `tip`) and `group` (a label
//! for leave-one-group-out validation; default: the wheel geometry). Any other column is
//! an error.
//!
//! The calibrated model is written as a wheel file ([`crate::WheelFile`]) with its
//! `[contact]`, `[soil]` and `[calibration]` tables, so that `--wheel-file` reads it back.

use crate::csv_table::{Column, Sign, read_table};
use crate::error::{IoError, Result, read_text};
use rover_design::calibrate::{SinkageKind, TestPoint};
use serde::{Deserialize, Serialize};
use std::path::Path;

const COLUMNS: [Column; 9] = [
    Column::required("radius_m", Sign::Positive),
    Column::required("width_m", Sign::Positive),
    Column::required("grousers", Sign::NonNegative),
    Column::required("grouser_height_m", Sign::NonNegative),
    Column::required("load_n", Sign::Positive),
    Column::required("slip", Sign::Any),
    Column::optional("sinkage_m", Sign::NonNegative),
    Column::optional("drawbar_pull_n", Sign::Any),
    Column::optional("torque_nm", Sign::Any),
];

/// The optional columns besides [`COLUMNS`].
const EXTRA: [&str; 3] = ["grouser_thickness_m", "sinkage_kind", "group"];

/// The header and the records of the text, with their lines: for the optional and text
/// columns that the numeric table reader does not read.
fn text_columns(text: &str, path: &Path) -> Result<(Vec<String>, Vec<csv::StringRecord>)> {
    let mut rdr = crate::csv_table::reader(text);
    let bad = |e: csv::Error| IoError::Data {
        path: path.to_path_buf(),
        line: 1,
        message: e.to_string(),
    };
    let header: Vec<String> = rdr.headers().map_err(bad)?.iter().map(str::to_string).collect();
    let records = rdr.records().collect::<std::result::Result<Vec<_>, _>>().map_err(bad)?;
    Ok((header, records))
}

/// Line of the header: the first line that is neither empty nor a comment.
fn header_line(text: &str) -> usize {
    text.lines()
        .position(|l| {
            let t = l.trim();
            !t.is_empty() && !t.starts_with('#')
        })
        .map_or(1, |i| i + 1)
}

/// Parse single-wheel test CSV text; `path` names the file in errors.
pub fn parse_test_points(text: &str, path: &Path) -> Result<Vec<TestPoint>> {
    // The fit's work grows with the rows: counted before anything is parsed.
    let limit = rover_physics::limits::MAX_CALIBRATION_ROWS;
    let n_rows = text
        .lines()
        .filter(|l| {
            let t = l.trim();
            !t.is_empty() && !t.starts_with('#')
        })
        .count()
        .saturating_sub(1);
    if n_rows > limit {
        return Err(IoError::Data {
            path: path.to_path_buf(),
            line: header_line(text),
            message: format!(
                "{n_rows} data rows, over the limit of {limit} rows of a calibration (each row is an \
                 equilibrium solved at every step of the fit; docs/limits.md)"
            ),
        });
    }
    let rows = read_table(text, path, COLUMNS)?;
    let (header, records) = text_columns(text, path)?;
    for (i, h) in header.iter().enumerate() {
        if !COLUMNS.iter().any(|c| c.name == h) && !EXTRA.contains(&h.as_str()) {
            return Err(IoError::Data {
                path: path.to_path_buf(),
                line: header_line(text),
                message: format!(
                    "unknown column '{h}' (column {}); known: {}, {}",
                    i + 1,
                    COLUMNS.iter().map(|c| c.name).collect::<Vec<_>>().join(", "),
                    EXTRA.join(", ")
                ),
            });
        }
    }
    let col = |name: &str| header.iter().position(|h| h == name);
    let (thick_col, kind_col, group_col) = (col(EXTRA[0]), col(EXTRA[1]), col(EXTRA[2]));
    rows.into_iter()
        .zip(records)
        .map(|(r, rec)| {
            let c = r.cells;
            let err = |message: String| IoError::Data {
                path: path.to_path_buf(),
                line: r.line,
                message,
            };
            let grousers = c[2].unwrap_or(0.0);
            if grousers.fract() != 0.0 {
                return Err(err(format!(
                    "column 'grousers' (column 3): {grousers} is not a whole number"
                )));
            }
            let slip = c[5].unwrap_or(0.0);
            if !(-1.0..=1.0).contains(&slip) {
                return Err(err(format!(
                    "column 'slip' (column 6): {slip} is out of range: valid range is [-1, 1]"
                )));
            }
            if c[6].is_none() && c[7].is_none() && c[8].is_none() {
                return Err(err(
                    "no measurement: give at least one of sinkage_m, drawbar_pull_n, torque_nm".into(),
                ));
            }
            let cell = |k: Option<usize>| k.and_then(|k| rec.get(k)).filter(|v| !v.is_empty());
            let grouser_thickness_m = match cell(thick_col) {
                None => None,
                Some(v) => match v.parse::<f64>() {
                    Ok(t) if t.is_finite() && t > 0.0 => Some(t),
                    _ => {
                        return Err(err(format!(
                            "column 'grouser_thickness_m' (column {}): '{v}' is not a number > 0",
                            thick_col.unwrap_or(0) + 1
                        )));
                    }
                },
            };
            let sinkage_kind = match cell(kind_col) {
                None => SinkageKind::Tip,
                Some(v) => SinkageKind::parse(v).ok_or_else(|| {
                    err(format!(
                        "column 'sinkage_kind' (column {}): '{v}' is not a sinkage the model gives (valid: tip, rim)",
                        kind_col.unwrap_or(0) + 1
                    ))
                })?,
            };
            Ok(TestPoint {
                radius_m: c[0].unwrap_or(0.0),
                width_m: c[1].unwrap_or(0.0),
                grousers: grousers as u32,
                grouser_height_m: c[3].unwrap_or(0.0),
                load_n: c[4].unwrap_or(0.0),
                slip,
                sinkage_m: c[6],
                drawbar_pull_n: c[7],
                torque_nm: c[8],
                grouser_thickness_m,
                sinkage_kind,
                group: cell(group_col).unwrap_or("").to_string(),
            })
        })
        .collect()
}

/// Read a single-wheel test CSV file.
pub fn read_test_points(path: &Path) -> Result<Vec<TestPoint>> {
    parse_test_points(&read_text(path)?, path)
}

/// One fitted value in the calibrated file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FittedValue {
    /// Parameter name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Value.
    pub value: f64,
    /// Standard error.
    pub std_error: f64,
}

/// Error of one quantity before and after calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuantityErrorRecord {
    /// Quantity with unit.
    pub quantity: String,
    /// Measurements.
    pub points: usize,
    /// RMSE before.
    pub rmse_before: f64,
    /// RMSE after.
    pub rmse_after: f64,
    /// Mean relative error before.
    pub mean_relative_error_before: f64,
    /// Mean relative error after.
    pub mean_relative_error_after: f64,
}

/// The `[calibration]` record of a calibrated file: what was fitted to what, and how well.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationRecord {
    /// The test data file.
    pub data: String,
    /// Number of measurements.
    pub measurements: usize,
    /// Degrees of freedom (measurements − parameters).
    pub dof: usize,
    /// Fitted parameters.
    pub fitted: Vec<FittedValue>,
    /// Errors per quantity.
    pub errors: Vec<QuantityErrorRecord>,
    /// Warnings of the fit.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Parameters that ended within 1 % of a bound of their valid range.
    #[serde(default)]
    pub at_bound: Vec<String>,
    /// Parameters that ended outside their plausible range.
    #[serde(default)]
    pub implausible: Vec<String>,
    /// Notes (measurements of zero left out of the relative errors).
    #[serde(default)]
    pub notes: Vec<String>,
    /// Correlation matrix of the fitted parameters, row by row in the order of `fitted`.
    #[serde(default)]
    pub correlation: Vec<Vec<f64>>,
    /// The combination of parameters the data determine least.
    #[serde(default)]
    pub least_determined: String,
    /// Posterior summaries, where `--posterior` drew samples.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub posterior: Vec<PosteriorRecord>,
}

/// Posterior summary of one sampled quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PosteriorRecord {
    /// Name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub sd: f64,
    /// 5 % quantile.
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
}

/// The errors before and after, one row per quantity.
pub fn error_table(r: &rover_design::calibrate::CalibrationReport) -> crate::Table {
    let mut t = crate::Table::new([
        "quantity",
        "points",
        "rmse_before",
        "rmse_after",
        "mean_relative_error_before",
        "mean_relative_error_after",
    ]);
    for (b, a) in r.before.iter().zip(&r.after) {
        t.push(vec![
            b.quantity.name().into(),
            b.points.into(),
            b.rmse.into(),
            a.rmse.into(),
            b.mean_relative_error.into(),
            a.mean_relative_error.into(),
        ]);
    }
    t
}

#[cfg(test)]
mod tests {
    /// 200,000 rows ran past two minutes without a word; past the limit the file is
    /// refused with its row count before it is parsed.
    #[test]
    fn regression_4_calibration_data_over_the_row_limit_are_refused() {
        let mut text =
            String::from("radius_m,width_m,grousers,grouser_height_m,load_n,slip,sinkage_m,drawbar_pull_n,torque_nm\n");
        for _ in 0..=rover_physics::limits::MAX_CALIBRATION_ROWS {
            text.push_str("0.045,0.06,0,0,48,0.5,0.012,2.08,0.86\n");
        }
        let e = parse_test_points(&text, Path::new("big.csv")).unwrap_err().to_string();
        assert!(e.contains("10001 data rows, over the limit of 10000 rows"), "{e}");
        let n = text.lines().count();
        let ok: String = text.lines().take(n - 1).map(|l| format!("{l}\n")).collect();
        assert_eq!(parse_test_points(&ok, Path::new("ok.csv")).unwrap().len(), 10_000);
    }

    use super::*;

    const HEADER: &str = "radius_m,width_m,grousers,grouser_height_m,load_n,slip,sinkage_m,drawbar_pull_n,torque_nm\n";

    #[test]
    fn empty_measurement_cells_are_missing_values() {
        let text = format!("{HEADER}0.09,0.11,0,0,80,0.5,,32.32,3.074\n");
        let p = parse_test_points(&text, Path::new("t.csv")).unwrap();
        assert_eq!(p[0].sinkage_m, None);
        assert_eq!(p[0].drawbar_pull_n, Some(32.32));
    }

    #[test]
    fn bad_cells_name_file_line_and_column() {
        for (row, needle) in [
            ("0.09,0.11,0,0,80,0.5,x,32,3\n", "'sinkage_m' (column 7): 'x'"),
            ("0.09,0.11,0,0,-80,0.5,,32,3\n", "'load_n' (column 5): -80"),
            ("0.09,0.11,0,0,80,0.5,,,\n", "no measurement"),
            ("0.09,,0,0,80,0.5,,32,3\n", "'width_m' (column 2) is empty"),
            ("0.09,0.11,0,0,80,1.5,,32,3\n", "'slip' (column 6): 1.5"),
        ] {
            let text = format!("{HEADER}0.06,0.10,0,0,48,0.5,0.0035,10.4,1.24\n{row}");
            let e = parse_test_points(&text, Path::new("t.csv")).unwrap_err().to_string();
            assert!(e.contains("t.csv: line 3") && e.contains(needle), "{e}");
        }
        // An unknown column and a sinkage the model does not give: one line each, naming
        // the file, the line and the column.
        let e = parse_test_points(
            &(HEADER.replace("torque_nm", "torque_nm,speed_m_s") + "0.06,0.10,0,0,48,0.5,,10,1,0.01\n"),
            Path::new("t.csv"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("t.csv: line 1") && e.contains("unknown column 'speed_m_s' (column 10)"),
            "{e}"
        );
        let e = parse_test_points(
            &(HEADER.replace("torque_nm", "torque_nm,sinkage_kind")
                + "0.06,0.10,0,0,48,0.5,0.003,10,1,rim\n0.06,0.10,0,0,48,0.5,0.003,10,1,axle\n"),
            Path::new("t.csv"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("t.csv: line 3") && e.contains("'sinkage_kind' (column 10): 'axle'"),
            "{e}"
        );
        assert!(!e.contains('\n'), "{e}");
        let ok = parse_test_points(
            &(HEADER.replace("torque_nm", "torque_nm,sinkage_kind,grouser_thickness_m,group")
                + "0.06,0.10,12,0.01,48,0.5,0.003,10,1,rim,0.002,lugged\n"),
            Path::new("t.csv"),
        )
        .unwrap();
        assert_eq!(ok[0].sinkage_kind, SinkageKind::Rim);
        assert_eq!(ok[0].grouser_thickness_m, Some(0.002));
        assert_eq!(ok[0].group, "lugged");
        let e = parse_test_points("radius_m,width_m\n0.1,0.1\n", Path::new("t.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 1") && e.contains("missing column 'grousers'"), "{e}");
    }
}
