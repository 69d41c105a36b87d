//! The journal of a sweep in progress: the rows done so far, one JSON
//! line each, in a directory beside `--out` that outlives a killed run
//! (`Staged::journal`). A sweep started again with the same `--out` and
//! the same fingerprint (program, base, plan) runs only the cases the
//! journal lacks; anything else starts it afresh.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use wingbeat::sweep::{CaseRow, Sweep};

const FINGERPRINT: &str = "fingerprint";
const ROWS: &str = "cases.jsonl";

/// An open journal.
pub struct Journal {
    dir: PathBuf,
    rows: Mutex<File>,
}

impl Journal {
    /// Opens the journal at `dir` for `sweep` (`keep`: whether cases keep
    /// their files, part of what must match): the rows it already holds,
    /// if it is this sweep's, else none and a fresh journal.
    pub fn open(dir: &Path, sweep: &Sweep, keep: bool) -> Result<(Journal, Vec<CaseRow>)> {
        let fingerprint = format!(
            "{}{}\n",
            sweep.fingerprint(),
            if keep { " keep-cases" } else { "" }
        );
        let done = match std::fs::read_to_string(dir.join(FINGERPRINT)) {
            Ok(f) if f == fingerprint => read_rows(&dir.join(ROWS), sweep),
            _ => None,
        };
        let done = match done {
            Some(rows) => rows,
            None => {
                if dir.exists() {
                    std::fs::remove_dir_all(dir).with_context(|| {
                        format!("removing the journal of another sweep, {}", dir.display())
                    })?;
                }
                std::fs::create_dir_all(dir.join("cases"))
                    .with_context(|| format!("making the sweep's journal {}", dir.display()))?;
                let p = dir.join(FINGERPRINT);
                std::fs::write(&p, &fingerprint)
                    .with_context(|| format!("writing {}", p.display()))?;
                Vec::new()
            }
        };
        let p = dir.join(ROWS);
        let rows = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&p)
            .with_context(|| format!("opening {}", p.display()))?;
        Ok((
            Journal {
                dir: dir.to_path_buf(),
                rows: Mutex::new(rows),
            },
            done,
        ))
    }

    /// Where a case keeps its files (`--keep-cases`).
    pub fn case_dir(&self, id: usize) -> PathBuf {
        self.dir.join("cases").join(format!("{id:06}"))
    }

    /// The directory of every case's files.
    pub fn cases_dir(&self) -> PathBuf {
        self.dir.join("cases")
    }

    /// Appends a row (one write of one line).
    pub fn record(&self, row: &CaseRow) -> Result<()> {
        let line = serde_json::to_string(row).expect("a row serializes") + "\n";
        let mut f = self.rows.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(line.as_bytes())
            .with_context(|| format!("writing the sweep's journal {}", self.dir.display()))
    }

    /// Removes the journal (after the results are in place).
    pub fn remove(self) {
        drop(self.rows);
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The rows of a journal, one per case (the first of any repeated), or
/// `None` if it is not usable: a line that does not read back (but the
/// last, which a killed run may have cut short) or a row whose point is
/// not the plan's.
fn read_rows(path: &Path, sweep: &Sweep) -> Option<Vec<CaseRow>> {
    let text = std::fs::read_to_string(path).ok()?;
    let complete = text.ends_with('\n');
    let lines: Vec<&str> = text.lines().collect();
    let mut rows = BTreeMap::new();
    for (i, line) in lines.iter().enumerate() {
        match serde_json::from_str::<CaseRow>(line) {
            Ok(r) => {
                let id = r.case_id;
                if id >= sweep.len() || r.values != sweep.point(id) {
                    return None;
                }
                rows.entry(id).or_insert(r);
            }
            Err(_) if i + 1 == lines.len() && !complete => {}
            Err(_) => return None,
        }
    }
    Some(rows.into_values().collect())
}
