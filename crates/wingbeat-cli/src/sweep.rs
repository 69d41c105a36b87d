//! `wingbeat sweep`: a sweep file's cases on all cores, resumable, into
//! `results.csv`, `results.parquet` and `sweep.json`.

use std::collections::HashSet;
use std::fmt::Write as _;
use std::sync::Mutex;

use anyhow::{Context, Result};
use wingbeat::sweep::{Built, CaseRow, Outcome, Ran, Sweep};
use wingbeat_core::summary::{RunInfo, Summary};

use crate::args::{OutputArgs, SweepArgs};
use crate::journal::Journal;

pub fn run(a: SweepArgs) -> Result<()> {
    let sweep = Sweep::read(&a.sweep)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs.map_or(0, usize::from))
        .build()
        .context("starting the worker threads")?;
    let args = OutputArgs::only(a.out.clone(), a.quiet);
    let out = crate::output::Output::begin(&args, "sweep")?;
    let (journal, mut rows) = Journal::open(out.journal(), &sweep, a.keep_cases)?;
    let done: HashSet<usize> = rows.iter().map(|r| r.case_id).collect();
    let todo: Vec<usize> = (0..sweep.len()).filter(|i| !done.contains(i)).collect();
    if !done.is_empty() && !a.quiet {
        eprintln!(
            "resuming {}: {} of {} cases were done by an earlier run; running the other {}",
            a.out.display(),
            done.len(),
            sweep.len(),
            todo.len()
        );
    }
    let progress = crate::progress::Progress::cases(todo.len() as u64, a.quiet);
    let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let fail = |e: anyhow::Error| {
        failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get_or_insert(e);
    };
    let keep = |id: usize, built: &Built, ran: &Ran| {
        if a.keep_cases {
            if let Err(e) = keep_case(&journal, &sweep, id, built, ran) {
                fail(e);
            }
        }
    };
    let new = pool.install(|| {
        sweep.run_with(&todo, keep, |row| {
            if let Err(e) = journal.record(row) {
                fail(e);
            }
            progress.done_step();
        })
    });
    progress.finish();
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    rows.extend(new);
    rows.sort_by_key(|r| r.case_id);
    write_results(&sweep, &rows, out.dir())?;
    if a.keep_cases {
        let to = out.dir().join("cases");
        std::fs::rename(journal.cases_dir(), &to)
            .with_context(|| format!("moving the cases' files into {}", to.display()))?;
    }
    let shown = out.shown(&out.dir().join("results.csv"));
    out.commit()?;
    journal.remove();
    if !a.quiet {
        print!("{}", terminal_table(&sweep, &rows));
        println!(
            "results: {} (and results.parquet, sweep.json)",
            shown.display()
        );
    }
    Ok(())
}

/// `results.csv`, `results.parquet` and `sweep.json` into `dir`.
fn write_results(sweep: &Sweep, rows: &[CaseRow], dir: &std::path::Path) -> Result<()> {
    let table = sweep.table(rows);
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).with_context(|| format!("writing {}", p.display()))
    };
    write("results.csv", table.csv().as_bytes())?;
    let parquet = table.parquet().context("encoding results.parquet")?;
    write("results.parquet", &parquet)?;
    let record = serde_json::to_string_pretty(&sweep.record(rows)).expect("serializes") + "\n";
    write("sweep.json", record.as_bytes())
}

/// A case's own files (`--keep-cases`): its scenario, `summary.json` and
/// `forces.csv`, in the journal until the sweep ends.
fn keep_case(journal: &Journal, sweep: &Sweep, id: usize, built: &Built, ran: &Ran) -> Result<()> {
    let dir = journal.case_dir(id);
    std::fs::create_dir_all(&dir).with_context(|| format!("making {}", dir.display()))?;
    let p = dir.join("scenario.toml");
    std::fs::write(&p, built.to_toml()).with_context(|| format!("writing {}", p.display()))?;
    let info = RunInfo {
        source: format!("{} case {id} ({})", sweep.source, sweep.describe(id)),
        weight: ran.weight,
        dimensionless: Default::default(),
        assumptions: sweep.assumptions(),
        planform: None,
    };
    let summary = Summary::new(&ran.analysis, &ran.model, &info);
    let p = dir.join("summary.json");
    std::fs::write(&p, summary.to_json() + "\n")
        .with_context(|| format!("writing {}", p.display()))?;
    let p = dir.join("forces.csv");
    std::fs::write(&p, wingbeat_formats::results::forces_csv(&ran.analysis))
        .with_context(|| format!("writing {}", p.display()))
}

/// The rows on the terminal: all of them up to 20, else a count.
fn terminal_table(sweep: &Sweep, rows: &[CaseRow]) -> String {
    let mut o = String::new();
    let failed = rows
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Error(_)))
        .count();
    let _ = writeln!(
        o,
        "{}: {} cases of `{}`{}",
        sweep.source,
        rows.len(),
        sweep.base.name(),
        if failed > 0 {
            format!(", {failed} failed (their status says why)")
        } else {
            String::new()
        }
    );
    if rows.len() > 20 {
        return o;
    }
    let heads: Vec<&str> = sweep.axes.iter().map(|x| x.spec.field.as_str()).collect();
    let width = |h: &str| h.len().max(12);
    for h in &heads {
        let _ = write!(o, "{h:>w$} ", w = width(h));
    }
    let _ = writeln!(
        o,
        "{:>11} {:>13} {:>11}",
        "lift_ratio", "I_y (N s)", "power (W)"
    );
    for r in rows {
        for (h, v) in heads.iter().zip(&r.values) {
            let _ = write!(o, "{v:>w$} ", w = width(h));
        }
        match &r.outcome {
            Outcome::Ok(m) => {
                let lr = m.lift_ratio.map_or("-".into(), |x| format!("{x:.3}"));
                let _ = writeln!(
                    o,
                    "{lr:>11} {:>13.4e} {:>11.4}",
                    m.impulse_one_wing_y_n_s, m.mean_power_w
                );
            }
            Outcome::Error(e) => {
                let _ = writeln!(o, "error: {e}");
            }
        }
    }
    o
}
