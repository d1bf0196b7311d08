//! Files of the multi-objective optimizer: the result CSV of a run (`nsga-front-csv/1`)
//! and the JSON checkpoint (`nsga-checkpoint/1`).
//!
//! The result CSV holds the final population so that anyone can score it with pymoo's own
//! indicators (`numpy.loadtxt(path, delimiter=",", comments="#", skiprows=...)`):
//!
//! ```text
//! # format: nsga-front-csv/1
//! # problem: zdt1
//! # seed: 1
//! # pop_size: 100
//! # n_gen: 250
//! # n_eval: 25000
//! # wall_s: 0.0213
//! x1,...,x30,f1,f2,cv
//! 0.99,...
//! ```
//!
//! `# key: value` metadata lines come first (more keys may follow the seven above: the
//! operator parameters), then the header `x1..xn,f1..fm,g1..gk,cv`, then one row per member.
//! Floats are in shortest round-trip form; non-finite values are `inf`, `-inf`, `NaN`.

use crate::error::{IoError, Result, read_text, write_file};
use rover_design::moo::{CHECKPOINT_FORMAT, Checkpoint, Nsga2State, RunStamp};
use std::path::Path;

/// Format tag of the result CSV.
pub const FRONT_CSV_FORMAT: &str = "nsga-front-csv/1";

/// One row of a result file.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Variables.
    pub x: Vec<f64>,
    /// Objectives (minimised).
    pub f: Vec<f64>,
    /// Constraints (≤ 0 feasible).
    pub g: Vec<f64>,
    /// Constraint violation.
    pub cv: f64,
}

/// A result file: metadata and the final population.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFile {
    /// Metadata in file order, `format` first.
    pub meta: Vec<(String, String)>,
    /// Number of variables.
    pub n_var: usize,
    /// Number of objectives.
    pub n_obj: usize,
    /// Number of constraints.
    pub n_constr: usize,
    /// The members.
    pub rows: Vec<RunRow>,
}

impl RunFile {
    /// The result file of a finished run that took `wall_s` seconds.
    pub fn from_state(s: &Nsga2State, wall_s: f64) -> Self {
        let p = &s.params;
        let meta = vec![
            ("format", FRONT_CSV_FORMAT.to_string()),
            ("problem", s.problem.clone()),
            ("seed", s.seed.to_string()),
            ("pop_size", p.pop_size.to_string()),
            ("n_gen", s.generation.to_string()),
            ("n_eval", s.n_eval.to_string()),
            ("wall_s", float(wall_s)),
            ("sbx_prob", float(p.sbx_prob)),
            ("sbx_eta", float(p.sbx_eta)),
            ("sbx_prob_var", float(p.sbx_prob_var)),
            ("sbx_prob_swap", float(p.sbx_prob_swap)),
            ("pm_eta", float(p.pm_eta)),
            ("pm_prob_var", float(p.pm_prob_var_for(s.n_var))),
            ("eliminate_duplicates", p.eliminate_duplicates.to_string()),
        ];
        Self {
            meta: meta.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
            n_var: s.n_var,
            n_obj: s.n_obj,
            n_constr: s.n_constr,
            rows: s
                .population
                .iter()
                .map(|m| RunRow {
                    x: m.x.clone(),
                    f: m.f.clone(),
                    g: m.g.clone(),
                    cv: m.cv,
                })
                .collect(),
        }
    }

    /// A metadata value.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.meta.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The objective vectors of the feasible rows (CV ≤ 0).
    pub fn feasible_objectives(&self) -> Vec<Vec<f64>> {
        self.rows.iter().filter(|r| r.cv <= 0.0).map(|r| r.f.clone()).collect()
    }

    /// The file's text.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for (k, v) in &self.meta {
            out.push_str(&format!("# {k}: {v}\n"));
        }
        out.push_str(&header(self.n_var, self.n_obj, self.n_constr).join(","));
        out.push('\n');
        for r in &self.rows {
            let cells: Vec<String> =
                r.x.iter()
                    .chain(&r.f)
                    .chain(&r.g)
                    .chain([&r.cv])
                    .map(|&v| float(v))
                    .collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// Parse the text of a result file; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let data = |line: usize, message: String| IoError::Data {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut meta = Vec::new();
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
        let (hline, head) = loop {
            match lines.next() {
                None => return Err(data(1, "no header line x1..xn,f1..fm,g1..gk,cv".into())),
                Some((i, l)) if l.starts_with('#') => {
                    let body = l[1..].trim();
                    let (k, v) = body
                        .split_once(':')
                        .ok_or_else(|| data(i, format!("metadata line '{l}' is not '# key: value'")))?;
                    meta.push((k.trim().to_string(), v.trim().to_string()));
                }
                Some((_, l)) if l.trim().is_empty() => {}
                Some((i, l)) => break (i, l),
            }
        };
        match meta.iter().find(|(k, _)| k == "format") {
            Some((_, v)) if v == FRONT_CSV_FORMAT => {}
            Some((_, v)) => return Err(data(1, format!("format is '{v}', expected '{FRONT_CSV_FORMAT}'"))),
            None => return Err(data(1, format!("no '# format: {FRONT_CSV_FORMAT}' line"))),
        }
        let cols: Vec<&str> = head.split(',').map(str::trim).collect();
        let count = |p: char| {
            cols.iter()
                .filter(|c| c.starts_with(p) && c[1..].parse::<usize>().is_ok())
                .count()
        };
        let (n_var, n_obj, n_constr) = (count('x'), count('f'), count('g'));
        let expected = header(n_var, n_obj, n_constr);
        if cols != expected || n_var == 0 || n_obj == 0 {
            return Err(data(
                hline,
                format!("header '{head}' is not x1..xn,f1..fm,g1..gk,cv (n ≥ 1, m ≥ 1)"),
            ));
        }
        let mut rows = Vec::new();
        for (i, l) in lines {
            if l.trim().is_empty() {
                continue;
            }
            let v: Vec<f64> = l
                .split(',')
                .zip(&expected)
                .map(|(c, name)| {
                    c.trim()
                        .parse::<f64>()
                        .map_err(|_| data(i, format!("column {name}: '{}' is not a number", c.trim())))
                })
                .collect::<Result<_>>()?;
            if v.len() != expected.len() || l.split(',').count() != expected.len() {
                return Err(data(
                    i,
                    format!("{} cells, expected {}", l.split(',').count(), expected.len()),
                ));
            }
            rows.push(RunRow {
                x: v[..n_var].to_vec(),
                f: v[n_var..n_var + n_obj].to_vec(),
                g: v[n_var + n_obj..n_var + n_obj + n_constr].to_vec(),
                cv: v[n_var + n_obj + n_constr],
            });
        }
        Ok(Self {
            meta,
            n_var,
            n_obj,
            n_constr,
            rows,
        })
    }
}

fn header(n: usize, m: usize, k: usize) -> Vec<String> {
    (1..=n)
        .map(|i| format!("x{i}"))
        .chain((1..=m).map(|i| format!("f{i}")))
        .chain((1..=k).map(|i| format!("g{i}")))
        .chain(["cv".to_string()])
        .collect()
}

/// Shortest round-trip form: plain decimals for ordinary magnitudes, exponent form for very
/// small or large ones; `inf`, `-inf`, `NaN` otherwise.
pub fn float(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Write a result file atomically.
pub fn write_run_csv(path: &Path, run: &RunFile) -> Result<()> {
    write_file(path, run.to_csv().as_bytes())
}

/// Read a result file.
pub fn read_run_csv(path: &Path) -> Result<RunFile> {
    RunFile::parse(&read_text(path)?, path)
}

/// Write a checkpoint atomically (JSON).
pub fn write_checkpoint(path: &Path, state: &Nsga2State) -> Result<()> {
    let text = serde_json::to_string(&Checkpoint::new(state.clone())).map_err(|e| IoError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_file(path, text.as_bytes())
}

/// Write a study's checkpoint atomically, with the stamp of its run.
pub fn write_stamped_checkpoint(path: &Path, state: &Nsga2State, stamp: &RunStamp) -> Result<()> {
    let cp = Checkpoint {
        run: Some(stamp.clone()),
        ..Checkpoint::new(state.clone())
    };
    let text = serde_json::to_string(&cp).map_err(|e| IoError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_file(path, text.as_bytes())
}

/// Read a checkpoint whole: the state and, for a study's, the stamp of its run.
pub fn read_checkpoint_file(path: &Path) -> Result<Checkpoint> {
    let text = read_text(path)?;
    parse_checkpoint(&text, path)
}

/// Parse checkpoint text; `path` names it in errors.
pub fn parse_checkpoint(text: &str, path: &Path) -> Result<Checkpoint> {
    let cp: Checkpoint = serde_json::from_str(text).map_err(|e| IoError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    if cp.format != CHECKPOINT_FORMAT {
        return Err(IoError::Parse {
            path: path.to_path_buf(),
            message: format!("format is '{}', expected '{CHECKPOINT_FORMAT}'", cp.format),
        });
    }
    Ok(cp)
}

/// Read a checkpoint.
pub fn read_checkpoint(path: &Path) -> Result<Nsga2State> {
    Ok(read_checkpoint_file(path)?.state)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rover_design::moo::{NoObserver, Nsga2, Nsga2Params, TestProblem};

    fn small_run(name: &str) -> Nsga2State {
        let p = Nsga2Params {
            pop_size: 12,
            n_gen: 5,
            ..Nsga2Params::default()
        };
        Nsga2::new(p)
            .unwrap()
            .run(&TestProblem::new(name).unwrap(), 3, &mut NoObserver)
            .unwrap()
    }

    #[test]
    fn result_csv_round_trips_exactly() {
        let s = small_run("tnk");
        let run = RunFile::from_state(&s, 0.125);
        let text = run.to_csv();
        assert!(
            text.starts_with("# format: nsga-front-csv/1\n# problem: tnk\n# seed: 3\n# pop_size: 12\n# n_gen: 5\n")
        );
        assert!(text.contains("\nx1,x2,f1,f2,g1,g2,cv\n"));
        let back = RunFile::parse(&text, Path::new("t.csv")).unwrap();
        assert_eq!(back, run);
        assert_eq!(back.meta("n_eval"), Some("60"));
    }

    #[test]
    fn float_form_is_short_and_exact() {
        for v in [0.1, 1.0 / 3.0, 1e-300, 2.5e20, -0.0, 123456.789, f64::INFINITY, 5e-324] {
            assert_eq!(float(v).parse::<f64>().unwrap().to_bits(), v.to_bits(), "{v}");
        }
        assert_eq!(float(1e-20), "1e-20");
        assert_eq!(float(0.25), "0.25");
        assert!(float(f64::NAN).parse::<f64>().unwrap().is_nan());
    }

    #[test]
    fn bad_files_are_named_with_their_line() {
        let p = Path::new("r.csv");
        let e = RunFile::parse("# format: other/1\nx1,f1,cv\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("other/1"), "{e}");
        let e = RunFile::parse("# format: nsga-front-csv/1\nx1,f1,cv\n0.5,abc,0\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3") && e.contains("column f1"), "{e}");
        let e = RunFile::parse("# format: nsga-front-csv/1\nx1,y,cv\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("header"), "{e}");
        let e = RunFile::parse("# format: nsga-front-csv/1\nx1,f1,cv\n0.5,1\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("2 cells, expected 3"), "{e}");
    }

    #[test]
    fn checkpoint_round_trips_bit_for_bit() {
        let s = small_run("zdt3");
        assert!(s.population.iter().any(|m| m.crowding.is_infinite()));
        let dir = std::env::temp_dir().join(format!("rover-io-moo-{}", std::process::id()));
        let path = dir.join("cp.json");
        write_checkpoint(&path, &s).unwrap();
        let back = read_checkpoint(&path).unwrap();
        assert!(back.bit_eq(&s));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
