//! The labels of result directories in legends and tables ([`run_labels`]): the ones
//! given, one per directory, or else each directory's name (the folder of a `train.csv` or
//! `metrics.json` given as a file).

use std::path::PathBuf;

/// Labels given, but not one per directory.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{labels} labels for {dirs} directories; give one label per directory")]
pub struct LabelCountError {
    /// Labels given.
    pub labels: usize,
    /// Directories given.
    pub dirs: usize,
}

/// The label of each of `dirs`: `given` (one per directory) when not empty, else the
/// directory's name.
pub fn run_labels(dirs: &[PathBuf], given: &[String]) -> Result<Vec<String>, LabelCountError> {
    if !given.is_empty() && given.len() != dirs.len() {
        return Err(LabelCountError {
            labels: given.len(),
            dirs: dirs.len(),
        });
    }
    Ok(dirs
        .iter()
        .enumerate()
        .map(|(i, d)| {
            given.get(i).cloned().unwrap_or_else(|| {
                let d = if d.ends_with(socnav_records::names::run::TRAIN_CSV)
                    || d.ends_with(socnav_records::names::eval::METRICS_JSON)
                {
                    d.parent().unwrap_or(d)
                } else {
                    d.as_path()
                };
                d.file_name().map_or_else(
                    || d.display().to_string(),
                    |n| n.to_string_lossy().into_owned(),
                )
            })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_default_to_directory_names_and_must_match_in_count() {
        let dirs = vec![
            PathBuf::from("runs/sarl"),
            PathBuf::from("runs/cadrl/train.csv"),
        ];
        assert_eq!(run_labels(&dirs, &[]).unwrap(), vec!["sarl", "cadrl"]);
        assert_eq!(
            run_labels(&dirs, &["A".into(), "B".into()]).unwrap(),
            vec!["A", "B"]
        );
        let e = run_labels(&dirs, &["A".into()]).unwrap_err().to_string();
        assert_eq!(
            e,
            "1 labels for 2 directories; give one label per directory"
        );
    }
}
