//! `predictor.csv`, one row per fit of SARL_f's reward predictor (the warm-up, then every
//! refit): its header and its one reader, used by the predictor monitor plot and by the
//! checkpoint rebuild. Columns are found by header name; an empty field reads as NaN (a
//! probe class that never occurred).

pub use crate::train_csv_row::CsvError;
use std::path::Path;

/// The header line a training run writes (`stage,episode,fit_steps,...`).
pub const HEADER: &str = "stage,episode,fit_steps,stored_steps,loss,state_accuracy,state_accuracy_balanced,segment_accuracy,probe_success,probe_other,probe_discomfort,probe_collision,shift,scale\n";

/// The probe classes, in column order.
pub const PROBES: [&str; 4] = ["success", "other", "discomfort", "collision"];

/// Largest accepted `predictor.csv`, bytes (a fit is a row of about 100 bytes).
pub const MAX_PREDICTOR_BYTES: u64 = 256 << 20;

/// Longest accepted line, bytes.
pub const MAX_LINE_BYTES: usize = 64 << 10;

/// One fit of the predictor.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// RL episode of the fit (0: warm-up).
    pub episode: f64,
    /// Cumulative optimisation steps of the predictor after the fit (NaN without the
    /// column).
    pub fit_steps: f64,
    /// Probe rewards: success, other, discomfort, collision (NaN when absent).
    pub probes: [f64; 4],
    /// Held-out accuracy: state (uniform pairs), state (balanced pairs), segment.
    pub accuracy: [f64; 3],
}

/// Reads `predictor.csv` at `path` (a regular file of at most [`MAX_PREDICTOR_BYTES`]).
pub fn read(path: &Path) -> Result<Vec<Fit>, CsvError> {
    let name = path.display().to_string();
    let io = |source| CsvError::Io {
        path: name.clone(),
        source,
    };
    let bytes = crate::read::read_regular(path, MAX_PREDICTOR_BYTES).map_err(io)?;
    let line_of = |i: usize| bytes[..i].iter().filter(|&&b| b == b'\n').count() + 1;
    let bad = |line, message: &str| CsvError::Bad {
        path: name.clone(),
        line,
        message: message.into(),
    };
    if let Some(i) = bytes.iter().position(|&b| b == 0) {
        return Err(bad(
            line_of(i),
            "NUL byte (a file cut short while being written, or not a text file)",
        ));
    }
    let text =
        std::str::from_utf8(&bytes).map_err(|e| bad(line_of(e.valid_up_to()), "not UTF-8 text"))?;
    parse(text, &name)
}

/// Parses the text of a `predictor.csv`; `name` labels errors.
pub fn parse(text: &str, name: &str) -> Result<Vec<Fit>, CsvError> {
    let err = |line: usize, message: String| CsvError::Bad {
        path: name.to_string(),
        line,
        message,
    };
    let mut lines = text.lines();
    let header = lines
        .next()
        .ok_or_else(|| err(1, "empty file (no header)".into()))?;
    if header.len() > MAX_LINE_BYTES {
        return Err(err(
            1,
            "the header line is too long (not a predictor.csv?)".into(),
        ));
    }
    let header: Vec<&str> = header.split(',').collect();
    let find = |n: &str| header.iter().position(|h| *h == n);
    let col = |n: &str| find(n).ok_or_else(|| err(1, format!("no `{n}` column")));
    let episode = col("episode")?;
    let fit_steps = find("fit_steps");
    let probe_cols: Vec<usize> = PROBES
        .iter()
        .map(|p| col(&format!("probe_{p}")))
        .collect::<Result<_, _>>()?;
    let acc_cols = [
        col("state_accuracy")?,
        col("state_accuracy_balanced")?,
        col("segment_accuracy")?,
    ];
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let n = i + 2;
        if line.trim().is_empty() {
            continue;
        }
        if line.len() > MAX_LINE_BYTES {
            return Err(err(
                n,
                format!(
                    "the line is longer than {} KiB (not a file this program wrote?)",
                    MAX_LINE_BYTES >> 10
                ),
            ));
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != header.len() {
            return Err(err(
                n,
                format!("{} fields, the header has {}", f.len(), header.len()),
            ));
        }
        let num = |c: usize| -> Result<f64, CsvError> {
            if f[c].is_empty() {
                return Ok(f64::NAN);
            }
            f[c].parse().map_err(|_| {
                err(
                    n,
                    format!("column `{}`: `{}` is not a number", header[c], f[c]),
                )
            })
        };
        out.push(Fit {
            episode: num(episode)?,
            fit_steps: fit_steps.map_or(Ok(f64::NAN), num)?,
            probes: [
                num(probe_cols[0])?,
                num(probe_cols[1])?,
                num(probe_cols[2])?,
                num(probe_cols[3])?,
            ],
            accuracy: [num(acc_cols[0])?, num(acc_cols[1])?, num(acc_cols[2])?],
        });
    }
    if out.is_empty() {
        return Err(err(2, "no fits recorded yet".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_parse_by_header_with_missing_probes_as_nan() {
        let text = format!(
            "{HEADER}warmup,0,100,500,0.5,0.9,0.8,0.7,1.0,,-0.5,-1.0,0,1\nrefit,50,200,900,0.4,0.91,0.81,0.71,1.1,0.1,-0.4,-1.1,0,1\n"
        );
        let fits = parse(&text, "p.csv").unwrap();
        assert_eq!(fits.len(), 2);
        assert_eq!((fits[1].episode, fits[1].fit_steps), (50.0, 200.0));
        assert!(fits[0].probes[1].is_nan());
        assert_eq!(fits[0].accuracy, [0.9, 0.8, 0.7]);
    }

    #[test]
    fn bad_files_name_line_and_column() {
        let e = parse("", "p.csv").unwrap_err().to_string();
        assert!(e.contains("p.csv:1") && e.contains("empty"), "{e}");
        let e = parse(HEADER, "p.csv").unwrap_err().to_string();
        assert!(e.contains("no fits"), "{e}");
        let e = parse("episode\n1\n", "p.csv").unwrap_err().to_string();
        assert!(e.contains("no `probe_success` column"), "{e}");
        let e = parse(
            &format!("{HEADER}warmup,x,1,1,1,1,1,1,1,1,1,1,0,1\n"),
            "p.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("p.csv:2") && e.contains("`episode`"), "{e}");
    }
}
