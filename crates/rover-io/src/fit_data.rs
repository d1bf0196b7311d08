//! Soil-test data files (CSV) for fitting, and the fitted soil file (TOML).
//!
//! Three CSV layouts, each with a header line naming the columns (any order; extra columns
//! are ignored; lines starting with `#` are comments; cells may be padded with spaces):
//!
//! | file | columns |
//! |---|---|
//! | pressure–sinkage (bevameter) | `plate_width_m,sinkage_m,pressure_pa` |
//! | peak shear strength | `normal_stress_pa,shear_strength_pa` |
//! | shear curves | `normal_stress_pa,displacement_m,shear_stress_pa` |
//!
//! Every error is an [`IoError::Data`](crate::IoError::Data) naming the file, the 1-based line (the header is
//! line 1) and the column by name and number: a missing column, an empty or non-numeric
//! cell, a negative sinkage, pressure, width, normal stress, strength or displacement.

use crate::csv_table::{Column, Sign, read_table};
use crate::error::{Result, read_text, write_file};
use crate::soil_file::SoilFile;
use rover_design::fit::{PlatePoint, ShearCurvePoint, ShearPeakPoint};
use rover_physics::soil::{Soil, SoilParams};
use std::path::Path;

/// Read required numeric columns (see [`crate::csv_table`]); one row of values per data line.
fn read_columns<const N: usize>(text: &str, path: &Path, columns: [Column; N]) -> Result<Vec<[f64; N]>> {
    // Every column is required, so every cell is `Some`.
    Ok(read_table(text, path, columns)?
        .into_iter()
        .map(|r| r.cells.map(|c| c.unwrap_or(f64::NAN)))
        .collect())
}

/// Parse a pressure–sinkage (bevameter) CSV text: `plate_width_m` > 0, `sinkage_m` ≥ 0,
/// `pressure_pa` ≥ 0. `path` names the file in errors.
pub fn parse_pressure_sinkage(text: &str, path: &Path) -> Result<Vec<PlatePoint>> {
    let rows = read_columns(
        text,
        path,
        [
            Column::required("plate_width_m", Sign::Positive),
            Column::required("sinkage_m", Sign::NonNegative),
            Column::required("pressure_pa", Sign::NonNegative),
        ],
    )?;
    Ok(rows
        .into_iter()
        .map(|[b, z, p]| PlatePoint {
            width_m: b,
            sinkage_m: z,
            pressure_pa: p,
        })
        .collect())
}

/// Parse a peak-shear-strength CSV text: `normal_stress_pa` ≥ 0, `shear_strength_pa` ≥ 0.
pub fn parse_shear_peak(text: &str, path: &Path) -> Result<Vec<ShearPeakPoint>> {
    let rows = read_columns(
        text,
        path,
        [
            Column::required("normal_stress_pa", Sign::NonNegative),
            Column::required("shear_strength_pa", Sign::NonNegative),
        ],
    )?;
    Ok(rows
        .into_iter()
        .map(|[s, t]| ShearPeakPoint {
            normal_stress_pa: s,
            shear_strength_pa: t,
        })
        .collect())
}

/// Parse a shear-curve CSV text: `normal_stress_pa` ≥ 0, `displacement_m` ≥ 0,
/// `shear_stress_pa` (any sign: readings near zero displacement scatter about zero).
pub fn parse_shear_curve(text: &str, path: &Path) -> Result<Vec<ShearCurvePoint>> {
    let rows = read_columns(
        text,
        path,
        [
            Column::required("normal_stress_pa", Sign::NonNegative),
            Column::required("displacement_m", Sign::NonNegative),
            Column::required("shear_stress_pa", Sign::Any),
        ],
    )?;
    Ok(rows
        .into_iter()
        .map(|[s, j, t]| ShearCurvePoint {
            normal_stress_pa: s,
            displacement_m: j,
            shear_stress_pa: t,
        })
        .collect())
}

/// Read a pressure–sinkage CSV file (see [`parse_pressure_sinkage`]).
pub fn read_pressure_sinkage(path: &Path) -> Result<Vec<PlatePoint>> {
    parse_pressure_sinkage(&read_text(path)?, path)
}

/// Read a peak-shear-strength CSV file (see [`parse_shear_peak`]).
pub fn read_shear_peak(path: &Path) -> Result<Vec<ShearPeakPoint>> {
    parse_shear_peak(&read_text(path)?, path)
}

/// Read a shear-curve CSV file (see [`parse_shear_curve`]).
pub fn read_shear_curve(path: &Path) -> Result<Vec<ShearCurvePoint>> {
    parse_shear_curve(&read_text(path)?, path)
}

/// The text of a fitted soil file: `comment` as `#` lines, then the soil TOML that
/// [`crate::load_soil`] reads. The text is parsed back and validated before it is returned,
/// so a soil that would not load is an error here rather than in a later command.
pub fn fitted_soil_text(params: &SoilParams, comment: &str, path: &Path) -> Result<(String, Soil)> {
    let mut text = String::new();
    for l in comment.lines() {
        text.push_str("# ");
        text.push_str(l);
        text.push('\n');
    }
    text.push_str(&SoilFile::from(params).to_toml());
    let soil = SoilFile::parse(&text, path)?;
    Ok((text, soil))
}

/// Write a fitted soil file atomically (see [`fitted_soil_text`]) and return the soil as it
/// reads back.
pub fn write_fitted_soil(path: &Path, params: &SoilParams, comment: &str) -> Result<Soil> {
    let (text, soil) = fitted_soil_text(params, comment, path)?;
    write_file(path, text.as_bytes())?;
    Ok(soil)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("ps.csv")
    }

    #[test]
    fn reads_columns_in_any_order_with_comments_and_extra_columns() {
        let text =
            "# bevameter run 3\nsinkage_m, pressure_pa, note, plate_width_m\n0.01, 1000, a, 0.1\n0.02,2000,b,0.1\n";
        let v = parse_pressure_sinkage(text, p()).unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(
            v[1],
            PlatePoint {
                width_m: 0.1,
                sinkage_m: 0.02,
                pressure_pa: 2000.0
            }
        );
    }

    #[test]
    fn missing_column_is_named_with_file_and_line() {
        let e = parse_pressure_sinkage("# run 1\n\nplate_width_m,sinkage_m\n0.1,0.01\n", p())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ps.csv") && e.contains("line 3") && e.contains("missing column 'pressure_pa'"),
            "{e}"
        );
    }

    #[test]
    fn non_numeric_cell_names_line_and_column() {
        let text = "plate_width_m,sinkage_m,pressure_pa\n0.1,0.01,1000\n0.1,0.02,12O0\n";
        let e = parse_pressure_sinkage(text, p()).unwrap_err().to_string();
        assert!(
            e.contains("ps.csv: line 3") && e.contains("'pressure_pa' (column 3)") && e.contains("'12O0'"),
            "{e}"
        );
        let e = parse_pressure_sinkage("plate_width_m,sinkage_m,pressure_pa\n0.1,NaN,5\n", p())
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("sinkage_m"), "{e}");
    }

    #[test]
    fn negative_sinkage_and_pressure_are_refused() {
        let e = parse_pressure_sinkage("plate_width_m,sinkage_m,pressure_pa\n0.1,-0.01,1000\n", p())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 2") && e.contains("'sinkage_m' (column 2): -0.01 is negative"),
            "{e}"
        );
        let e = parse_pressure_sinkage("plate_width_m,sinkage_m,pressure_pa\n0.1,0.01,1\n\n0.1,0.02,-5\n", p())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 4") && e.contains("'pressure_pa' (column 3): -5"),
            "{e}"
        );
    }

    #[test]
    fn short_row_and_empty_file_are_errors_not_panics() {
        let e = parse_shear_curve("normal_stress_pa,displacement_m,shear_stress_pa\n1e4,0.001\n", p())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 2") && e.contains("'shear_stress_pa' (column 3) is empty"),
            "{e}"
        );
        let e = parse_shear_peak("normal_stress_pa,shear_strength_pa\n", p())
            .unwrap_err()
            .to_string();
        assert!(e.contains("no data rows"), "{e}");
        assert!(parse_shear_peak("", p()).is_err());
    }

    #[test]
    fn shear_stress_may_be_negative_but_displacement_may_not() {
        let ok = parse_shear_curve("normal_stress_pa,displacement_m,shear_stress_pa\n1e4,0.0005,-12\n", p()).unwrap();
        assert_eq!(ok[0].shear_stress_pa, -12.0);
        let e = parse_shear_curve("normal_stress_pa,displacement_m,shear_stress_pa\n1e4,-0.0005,12\n", p())
            .unwrap_err()
            .to_string();
        assert!(e.contains("displacement_m"), "{e}");
    }

    #[test]
    fn fitted_soil_text_loads_back() {
        let s = rover_physics::soil::preset("kls1-bevameter").unwrap();
        let (text, back) =
            fitted_soil_text(s.params(), "fitted: kc, kphi, n\nfrom x.csv", Path::new("o.toml")).unwrap();
        assert!(text.starts_with("# fitted: kc, kphi, n\n# from x.csv\n"), "{text}");
        assert_eq!(back.pressure_sinkage(), s.pressure_sinkage());
    }
}
