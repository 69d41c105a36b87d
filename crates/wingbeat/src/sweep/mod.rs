//! Parameter sweeps: one base scenario run at many points, each point a
//! value for every axis (a scenario field), from a sweep file (TOML,
//! `version = 1`; the guide's sweep page is its reference).
//!
//! [`Sweep`] is the checked sweep: the base scenario with the files it
//! names read, the axes resolved against it, and every case's scenario
//! built and checked before anything runs. [`Sweep::run`] runs cases on
//! all cores; each case's result depends only on its point, so any
//! subset of cases, in any order, on any machine, gives the same rows
//! (the command line resumes from them, the Python package spreads them
//! over Dask workers).

mod case;
mod field;
pub mod sensitivity;
mod spec;

use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use wingbeat_formats::table::{Cells, Table};

pub use case::{Base, BirdCase, Built, Metrics, Ran};
pub use field::FieldPath;
pub use spec::{
    AxisFile, Distribution, Plan, Range, Replicates, SweepFile, Values, MAX_CASES, VERSION,
};

use field::Leaf;

/// One axis, resolved against the base.
#[derive(Debug, Clone)]
pub struct Axis {
    /// As written.
    pub spec: AxisFile,
    /// The field path.
    pub field: FieldPath,
    /// The axis's values.
    pub values: Values,
    /// Line of the `[[axis]]` in the sweep file (from 1).
    pub line: usize,
    leaves: Vec<Leaf>,
}

/// A checked sweep (see the module docs).
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The file as written.
    pub file: SweepFile,
    /// Where it came from, for messages.
    pub source: String,
    /// The base scenario.
    pub base: Base,
    /// The axes.
    pub axes: Vec<Axis>,
    tree: toml::Value,
    points: Vec<Vec<f64>>,
    /// Runs of each point (1 without `replicates`).
    per_point: usize,
}

/// One case's result: its point and what the engine made of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRow {
    /// The case's index in the plan, from 0.
    pub case_id: usize,
    /// The axes' values (the fields' units, or factors for `scale` axes).
    pub values: Vec<f64>,
    /// The replicate of its point, with `replicates` (from 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replicate: Option<usize>,
    /// The outputs, or the engine's error for this case.
    pub outcome: Outcome,
}

/// A case's outputs or its error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// It ran.
    Ok(Metrics),
    /// The engine refused it (the message names what was wrong).
    Error(String),
}

/// `sweep.json`: the spec and where the results come from.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRecord {
    /// The sweep file format's version.
    pub sweep_version: u32,
    /// The program's version.
    pub wingbeat_version: &'static str,
    /// The sweep file.
    pub source: String,
    /// The base as the file names it (`markers: FILE` for a markers base).
    pub base: String,
    /// The replicates of each point, for a markers base.
    pub replicates: Option<Replicates>,
    /// The base scenario's name.
    pub base_name: String,
    /// A bird's case.
    pub case: Option<&'static str>,
    /// The plan.
    pub plan: Plan,
    /// Points of a sampled plan.
    pub samples: Option<usize>,
    /// Seed of a sampled plan.
    pub seed: Option<u64>,
    /// The axes as written.
    pub axes: Vec<AxisFile>,
    /// Cases in the plan.
    pub cases: usize,
    /// Cases that ran.
    pub cases_ok: usize,
    /// Cases the engine refused (their `status` says why).
    pub cases_failed: usize,
    /// SHA-256 of the program version, base scenario and every point: a
    /// resumed sweep continues only a journal of the same fingerprint.
    pub fingerprint: String,
    /// The columns of `results.csv` and `results.parquet` and what each holds.
    pub columns: Vec<ColumnRecord>,
    /// What the results assume.
    pub assumptions: Vec<String>,
    /// The base scenario in full (TOML), so the sweep can be run again
    /// without its files.
    pub base_scenario: String,
}

/// A column of the results table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnRecord {
    /// Its header.
    pub name: String,
    /// What it holds, with the unit.
    pub description: String,
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

impl Sweep {
    /// Reads and checks a sweep file (paths in it are relative to it).
    pub fn read(path: &Path) -> Result<Sweep> {
        let (text, dir) = Sweep::read_text(path)?;
        Sweep::from_toml(&text, &path.display().to_string(), &dir)
    }

    /// A sweep file's text and the directory its paths start from.
    pub fn read_text(path: &Path) -> Result<(String, std::path::PathBuf)> {
        let text = wingbeat_formats::input_file::read_text(
            path,
            wingbeat_formats::input_file::Kind::Sweep,
        )?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        Ok((text, dir))
    }

    /// Checks a sweep file's text; `source` names it in messages, `dir` is
    /// where its relative paths start.
    pub fn from_toml(text: &str, source: &str, dir: &Path) -> Result<Sweep> {
        let sweep = Sweep::parse(text, source, dir)?;
        sweep.check_cases()?;
        Ok(sweep)
    }

    /// [`Sweep::from_toml`] without building every case's scenario first:
    /// for a batch of a sweep already checked whole (a Dask task), whose
    /// cases' rows still carry any error of their own.
    pub fn parse(text: &str, source: &str, dir: &Path) -> Result<Sweep> {
        let file: SweepFile =
            toml::from_str(text).map_err(|e| anyhow!("{source}: not a sweep file: {e}"))?;
        if file.version != VERSION {
            bail!(
                "{source}: version: this program reads sweep files of version {VERSION}, got {}",
                file.version
            );
        }
        let base = base(&file, source, dir)?;
        let tree = base.tree();
        let per_point = replicates(&file, &base, source)?;
        if file.axis.is_empty() && file.replicates.is_none() {
            bail!("{source}: no [[axis]]: a sweep varies at least one field (or, for a markers base, has `replicates`)");
        }
        let mut axes: Vec<Axis> = Vec::new();
        for a in &file.axis {
            let line = line_of(text, a.span().start);
            let spec = a.get_ref().clone();
            let at = |m: String| anyhow!("{source}, line {line}: axis `{}`: {m}", spec.field);
            let field = FieldPath::parse(&spec.field).map_err(at)?;
            let leaves = field.leaves(&tree).map_err(at)?;
            let values = spec.values(file.plan).map_err(at)?;
            check_kind(&spec, &values, &leaves).map_err(at)?;
            if let Some(other) = axes.iter().find(|b| b.spec.field == spec.field) {
                return Err(at(format!(
                    "the same field as the axis on line {}",
                    other.line
                )));
            }
            axes.push(Axis {
                spec,
                field,
                values,
                line,
                leaves,
            });
        }
        let points = plan_points(&file, &axes, source)?;
        if points.len().saturating_mul(per_point) > MAX_CASES {
            bail!(
                "{source}: {} points x {per_point} replicates is more than {MAX_CASES} cases",
                points.len()
            );
        }
        Ok(Sweep {
            file,
            source: source.to_string(),
            base,
            axes,
            tree,
            points,
            per_point,
        })
    }

    /// Builds every point's scenario, so that a value out of a field's
    /// range is refused before anything runs.
    fn check_cases(&self) -> Result<()> {
        let bad = (0..self.points.len())
            .into_par_iter()
            .find_first(|&p| self.build(p * self.per_point).is_err());
        if let Some(p) = bad {
            let i = p * self.per_point;
            let e = self.build(i).expect_err("it failed");
            bail!("{}: case {i} ({}): {e}", self.source, self.describe(i));
        }
        Ok(())
    }

    /// The base as the sweep file names it (`markers: FILE` for a markers
    /// base).
    #[must_use]
    pub fn base_named(&self) -> String {
        match &self.base {
            Base::Markers { options, .. } => format!("markers: {}", options.file.display()),
            _ => self.file.base.as_str().unwrap_or_default().to_string(),
        }
    }

    /// A markers base's C3D files read by `read` (the command line reads
    /// them in a process of its own); nothing for other bases.
    #[must_use]
    pub fn with_c3d_reader(mut self, read: crate::motion_capture::C3dReader) -> Sweep {
        if let Base::Markers { read_c3d, .. } = &mut self.base {
            *read_c3d = read;
        }
        self
    }

    /// `field = value, ...` of a case (and its replicate).
    #[must_use]
    pub fn describe(&self, id: usize) -> String {
        let mut parts: Vec<String> = self
            .axes
            .iter()
            .zip(self.point(id))
            .map(|(a, v)| {
                if a.spec.scale {
                    format!("{} x {v}", a.spec.field)
                } else {
                    format!("{} = {v}", a.spec.field)
                }
            })
            .collect();
        parts.extend(self.replicate(id).map(|r| format!("replicate {r}")));
        parts.join(", ")
    }

    /// Cases in the plan: its points times the replicates of each.
    #[must_use]
    pub fn len(&self) -> usize {
        self.points.len() * self.per_point
    }

    /// Whether the plan has no cases (never, once checked).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A case's point: one value per axis (a point's replicates follow
    /// one another: case `p r + i` is replicate `i` of point `p`).
    #[must_use]
    pub fn point(&self, id: usize) -> &[f64] {
        &self.points[id / self.per_point]
    }

    /// A case's replicate, with `replicates`.
    #[must_use]
    pub fn replicate(&self, id: usize) -> Option<usize> {
        self.file.replicates.map(|_| id % self.per_point)
    }

    /// A case's marker noise: standard deviation (m) and seed.
    fn noise(&self, id: usize) -> Option<(f64, u64)> {
        let r = self.file.replicates?;
        (r.noise_mm > 0.0).then(|| {
            let i = (id % self.per_point) as u64;
            (r.noise_mm * 1e-3, r.seed.wrapping_add(i))
        })
    }

    /// A case's scenario, checked.
    pub fn build(&self, id: usize) -> Result<Built, String> {
        let mut tree = self.tree.clone();
        for (a, &v) in self.axes.iter().zip(self.point(id)) {
            field::set(&mut tree, &a.leaves, v, a.spec.scale);
        }
        self.base.build(tree)
    }

    /// Runs one case; an error of the engine is the row's outcome.
    #[must_use]
    pub fn run_case(&self, id: usize) -> CaseRow {
        self.run_case_with(id, |_, _| {})
    }

    /// Runs one case and hands its scenario and analysis, when it ran, to
    /// `keep` before they are dropped.
    pub fn run_case_with(&self, id: usize, keep: impl FnOnce(&Built, &Ran)) -> CaseRow {
        let outcome = match self.build(id) {
            Err(e) => Outcome::Error(e),
            Ok(b) => match self.base.run(&b, self.noise(id)) {
                Err(e) => Outcome::Error(e),
                Ok(ran) => {
                    let m = Metrics::of_all(&ran.analyses, ran.weight);
                    keep(&b, &ran);
                    Outcome::Ok(m)
                }
            },
        };
        CaseRow {
            case_id: id,
            values: self.point(id).to_vec(),
            replicate: self.replicate(id),
            outcome,
        }
    }

    /// Runs the cases `ids` on all cores, calling `done` as each ends (from
    /// any thread); the rows come back in the order of `ids`.
    pub fn run(&self, ids: &[usize], done: impl Fn(&CaseRow) + Sync) -> Vec<CaseRow> {
        self.run_with(ids, |_, _, _| {}, done)
    }

    /// [`Sweep::run`], handing each case that ran to `keep` (its id,
    /// scenario and analysis) before `done` sees its row.
    pub fn run_with(
        &self,
        ids: &[usize],
        keep: impl Fn(usize, &Built, &Ran) + Sync,
        done: impl Fn(&CaseRow) + Sync,
    ) -> Vec<CaseRow> {
        ids.par_iter()
            .map(|&i| {
                let r = self.run_case_with(i, |b, ran| keep(i, b, ran));
                done(&r);
                r
            })
            .collect()
    }

    /// SHA-256 (hex) of the program version, base scenario, case, axes and
    /// every point's bits.
    #[must_use]
    pub fn fingerprint(&self) -> String {
        let mut h = Sha256::new();
        h.update(env!("CARGO_PKG_VERSION"));
        h.update([0]);
        h.update(self.base.toml());
        h.update([0]);
        h.update(self.case_key().unwrap_or(""));
        for a in &self.axes {
            h.update([0]);
            h.update(&a.spec.field);
            h.update([u8::from(a.spec.scale)]);
        }
        if let Some(r) = self.file.replicates {
            h.update([1]);
            h.update(r.count.to_le_bytes());
            h.update(r.noise_mm.to_bits().to_le_bytes());
            h.update(r.seed.to_le_bytes());
        }
        for p in &self.points {
            for v in p {
                h.update(v.to_bits().to_le_bytes());
            }
        }
        format!("{:x}", h.finalize())
    }

    fn case_key(&self) -> Option<&'static str> {
        match &self.base {
            Base::Bird { case, .. } => Some(case.key()),
            Base::Wing { .. } | Base::Markers { .. } => None,
        }
    }

    /// The results table's column names and what each holds.
    #[must_use]
    pub fn columns(&self) -> Vec<(String, String)> {
        let mut c: Vec<(String, String)> = self
            .axes
            .iter()
            .map(|a| {
                let what = if a.spec.scale {
                    "the factor the base's values of this field were multiplied by"
                } else {
                    "the value given to this field, in the field's unit"
                };
                (a.spec.field.clone(), what.to_string())
            })
            .collect();
        if self.file.replicates.is_some() {
            c.push((
                "replicate".into(),
                "the replicate of its point, from 0 (its marker noise drawn from seed + replicate)"
                    .into(),
            ));
        }
        let of = if matches!(self.base, Base::Markers { .. }) {
            ", the mean over the trial's wingbeats"
        } else {
            ""
        };
        let fixed = [
            (
                "lift_ratio",
                "2 I_y / (m g T), dimensionless; empty without a mass",
            ),
            (
                "impulse_one_wing_y_n_s",
                "vertical impulse of one wing over the wingbeat (N s)",
            ),
            (
                "mean_force_one_wing_y_n",
                "mean vertical force of one wing (N)",
            ),
            ("mean_power_w", "mean aerodynamic power of one wing (W)"),
        ];
        c.extend(
            fixed
                .iter()
                .map(|(n, w)| (n.to_string(), format!("{w}{of}"))),
        );
        for (name, term) in
            Metrics::share_columns()
                .into_iter()
                .zip(["lift", "drag", "added-mass", "rotational"])
        {
            c.push((name, format!("the {term} term's share of the vertical impulse (dimensionless); empty when that impulse is zero")));
        }
        c.push((
            "status".into(),
            "`ok`, or the error that stopped this case".into(),
        ));
        c.push((
            "case_id".into(),
            "the case's index in the plan, from 0".into(),
        ));
        c
    }

    /// The results table, rows in `case_id` order.
    #[must_use]
    pub fn table(&self, rows: &[CaseRow]) -> Table {
        let mut rows: Vec<&CaseRow> = rows.iter().collect();
        rows.sort_by_key(|r| r.case_id);
        let metric = |f: &dyn Fn(&Metrics) -> Option<f64>| {
            Cells::Float(
                rows.iter()
                    .map(|r| match &r.outcome {
                        Outcome::Ok(m) => f(m),
                        Outcome::Error(_) => None,
                    })
                    .collect(),
            )
        };
        let names = self.columns();
        let mut t = Table::default();
        for (i, a) in self.axes.iter().enumerate() {
            t.push(
                &a.spec.field,
                Cells::Float(rows.iter().map(|r| Some(r.values[i])).collect()),
            );
        }
        let mut n = self.axes.len();
        if self.file.replicates.is_some() {
            let r = rows.iter().map(|r| r.replicate.unwrap_or(0) as i64);
            t.push("replicate", Cells::Int(r.collect()));
            n += 1;
        }
        t.push(&names[n].0, metric(&|m| m.lift_ratio));
        t.push(&names[n + 1].0, metric(&|m| Some(m.impulse_one_wing_y_n_s)));
        t.push(
            &names[n + 2].0,
            metric(&|m| Some(m.mean_force_one_wing_y_n)),
        );
        t.push(&names[n + 3].0, metric(&|m| Some(m.mean_power_w)));
        for k in 0..4 {
            t.push(
                &names[n + 4 + k].0,
                metric(&|m| m.vertical_shares.map(|s| s[k])),
            );
        }
        t.push(
            "status",
            Cells::Text(
                rows.iter()
                    .map(|r| match &r.outcome {
                        Outcome::Ok(_) => "ok".to_string(),
                        Outcome::Error(e) => format!("error: {e}"),
                    })
                    .collect(),
            ),
        );
        t.push(
            "case_id",
            Cells::Int(rows.iter().map(|r| r.case_id as i64).collect()),
        );
        t
    }

    /// What the results assume, for `sweep.json` and the report.
    #[must_use]
    pub fn assumptions(&self) -> Vec<String> {
        let mut a = Vec::new();
        match &self.base {
            Base::Bird { scenario, case, .. } => {
                if self.file.base.as_str() == Some("blackbird") {
                    a.push("The base is wingbeat's built-in Red-winged blackbird: a reconstruction from the dimensions published in Kaplan's thesis and the joint-angle curves it describes, not the thesis's scanned bird or its motion capture.".into());
                }
                a.push(format!("Every case runs the study case `{}`.", case.key()));
                if !self.axes.iter().any(|x| x.spec.field == "bird.mass_kg") {
                    a.push(format!(
                        "Mass {} kg in every case: {}.",
                        scenario.bird.mass_kg, scenario.bird.mass_source
                    ));
                }
            }
            Base::Markers { options, .. } => {
                if let Ok(st) = crate::motion_capture::settings(options) {
                    a.extend(st.assumptions);
                }
                let varied = |f: &str| self.axes.iter().any(|x| x.spec.field.starts_with(f));
                if let (Some(m), false) = (options.flight.mass, varied("flight.mass")) {
                    a.push(format!("Mass {m} kg in every case, as the base's options give it: not measured with the trial unless its source says so."));
                }
                if let (Some(v), false) = (
                    options.flight.flight_velocity,
                    varied("flight.flight_velocity"),
                ) {
                    a.push(format!("Flight velocity ({}, {}, {}) m/s in every case, as the base's options give it, added to every marker's velocity: not measured with the trial unless its source says so.", v[0], v[1], v[2]));
                }
                a.push("Each case's outputs are the means over the trial's whole wingbeats, found on the markers as recorded.".into());
                if let Some(r) = self.file.replicates.filter(|r| r.noise_mm > 0.0) {
                    a.push(format!("Each point is run {} times, with Gaussian noise of {} mm (standard deviation) added to every tracked marker coordinate before the same cleaning (replicate r from seed {} + r).", r.count, r.noise_mm, r.seed));
                }
            }
            Base::Wing { scenario, .. } => {
                if self.file.base.as_str() == Some("hover") {
                    a.push("The base is wingbeat's built-in hovering wing: a semi-elliptical planform with Berman & Wang's (2007) kinematic shapes, an illustration rather than a measured insect.".into());
                }
                if scenario.body.is_none() {
                    a.push(
                        "The base gives no mass ([body] mass_kg), so there is no lift ratio."
                            .into(),
                    );
                }
            }
        }
        if !self
            .axes
            .iter()
            .any(|x| x.spec.field.starts_with("flight.velocity_m_s"))
        {
            let v = match &self.base {
                Base::Bird { scenario, .. } => scenario.flight.velocity_m_s,
                Base::Wing { scenario, .. } => scenario.flight.velocity_m_s,
                Base::Markers { .. } => return a,
            };
            a.push(format!(
                "Flight velocity ({}, {}, {}) m/s in every case, from the base scenario.",
                v[0], v[1], v[2]
            ));
        }
        a
    }

    /// `sweep.json`'s record, given the rows that ran.
    #[must_use]
    pub fn record(&self, rows: &[CaseRow]) -> SweepRecord {
        let failed = rows
            .iter()
            .filter(|r| matches!(r.outcome, Outcome::Error(_)))
            .count();
        SweepRecord {
            sweep_version: VERSION,
            wingbeat_version: env!("CARGO_PKG_VERSION"),
            source: self.source.clone(),
            base: self.base_named(),
            replicates: self.file.replicates,
            base_name: self.base.name().to_string(),
            case: self.case_key(),
            plan: self.file.plan,
            samples: self.file.samples,
            seed: (self.file.plan != Plan::Grid).then(|| self.file.seed.unwrap_or(0)),
            axes: self.axes.iter().map(|a| a.spec.clone()).collect(),
            cases: self.len(),
            cases_ok: rows.len() - failed,
            cases_failed: failed,
            fingerprint: self.fingerprint(),
            columns: self
                .columns()
                .into_iter()
                .map(|(name, description)| ColumnRecord { name, description })
                .collect(),
            assumptions: self.assumptions(),
            base_scenario: self.base.toml(),
        }
    }
}

/// The base scenario the file names, with its case.
fn base(file: &SweepFile, source: &str, dir: &Path) -> Result<Base> {
    use wingbeat_formats::scenario::{read_any, AnyScenario};
    let name = match &file.base {
        toml::Value::String(s) => s.as_str(),
        toml::Value::Table(t) if t.len() == 1 && t.contains_key("markers") => {
            return markers_base(&t["markers"], file, source, dir);
        }
        _ => bail!("{source}: base: give a built-in scenario (`blackbird`, `hover`), a scenario file's path, or `{{ markers = {{ file = ..., ... }} }}` (the options of a markers run)"),
    };
    let any = match name {
        "blackbird" => AnyScenario::Bird(
            Box::new(wingbeat_bird::Scenario::blackbird()),
            Default::default(),
        ),
        "hover" => AnyScenario::Wing(
            Box::new(wingbeat_wing::WingScenario::hover()),
            Default::default(),
        ),
        path => {
            let p = dir.join(path);
            if !p.is_file() {
                bail!("{source}: base: `{path}` is neither a built-in scenario (`blackbird`, `hover`) nor a scenario file ({} does not exist)", p.display());
            }
            read_any(&p).with_context(|| format!("{source}: base"))?
        }
    };
    Ok(match any {
        AnyScenario::Bird(scenario, loaded) => {
            let key = file.case.as_deref().ok_or_else(|| {
                anyhow!(
                    "{source}: case: a bird's sweep names the case each point runs: one of {}",
                    BirdCase::NAMES.join(", ")
                )
            })?;
            let case = BirdCase::from_key(key).ok_or_else(|| {
                anyhow!(
                    "{source}: case: `{key}` is not a case; one of {}",
                    BirdCase::NAMES.join(", ")
                )
            })?;
            Base::Bird {
                scenario,
                loaded,
                case,
            }
        }
        AnyScenario::Wing(scenario, loaded) => {
            if file.case.is_some() {
                bail!("{source}: case: an angle-driven wing has no study cases; remove `case`");
            }
            Base::Wing { scenario, loaded }
        }
    })
}

/// A markers base: the options of a markers run (the keys of
/// `wingbeat.markers`, `MarkersOptions`), the marker file relative to the
/// sweep file.
fn markers_base(v: &toml::Value, file: &SweepFile, source: &str, dir: &Path) -> Result<Base> {
    if file.case.is_some() {
        bail!("{source}: case: a markers base has no study cases; remove `case`");
    }
    let mut options: crate::motion_capture::MarkersOptions = v
        .clone()
        .try_into()
        .map_err(|e: toml::de::Error| anyhow!("{source}: base.markers: {e}"))?;
    if options.file.as_os_str().is_empty() {
        bail!("{source}: base.markers.file: the marker file is needed");
    }
    options.file = dir.join(&options.file);
    if !options.file.is_file() {
        bail!(
            "{source}: base.markers.file: {} is not a file",
            options.file.display()
        );
    }
    if options.noise_mm.is_some() {
        bail!("{source}: base.markers.noise_mm: a sweep's marker noise is its `replicates`; remove noise_mm");
    }
    crate::motion_capture::settings(&options)
        .map_err(|e| anyhow!("{source}: base.markers: {e:#}"))?;
    Ok(Base::Markers {
        options: Box::new(options),
        read_c3d: crate::motion_capture::read_c3d_here,
    })
}

/// Runs of each point: `replicates.count` for a markers base, else 1.
fn replicates(file: &SweepFile, base: &Base, source: &str) -> Result<usize> {
    let Some(r) = file.replicates else {
        return Ok(1);
    };
    if !matches!(base, Base::Markers { .. }) {
        bail!("{source}: replicates: only a markers base has marker noise to replicate");
    }
    if r.count == 0 || r.count > MAX_CASES {
        bail!(
            "{source}: replicates.count: must be 1..{MAX_CASES}, got {}",
            r.count
        );
    }
    if !(r.noise_mm.is_finite() && r.noise_mm >= 0.0) {
        bail!("{source}: replicates.noise_mm: must be zero or a positive number of millimetres, got {}", r.noise_mm);
    }
    Ok(r.count)
}

/// An integer field (a count) takes only whole values, set, not scaled.
fn check_kind(spec: &AxisFile, values: &Values, leaves: &[Leaf]) -> Result<(), String> {
    if !leaves.iter().any(|l| l.integer) {
        return Ok(());
    }
    if spec.scale {
        return Err("a whole-number field cannot be scaled; give its values".into());
    }
    match values {
        Values::Sampled(_) => {
            Err("a whole-number field takes `values` or `range`, not a distribution".into())
        }
        Values::List(v) => match v.iter().find(|x| x.fract() != 0.0 || x.abs() > 9.0e15) {
            Some(x) => Err(format!("{x} is not a whole number, which this field needs")),
            None => Ok(()),
        },
    }
}

fn plan_points(file: &SweepFile, axes: &[Axis], source: &str) -> Result<Vec<Vec<f64>>> {
    let values: Vec<Values> = axes.iter().map(|a| a.values.clone()).collect();
    match file.plan {
        Plan::Grid => {
            if file.samples.is_some() || file.seed.is_some() {
                bail!("{source}: samples, seed: a grid has neither (they are for `plan = \"random\"` or `\"latin-hypercube\"`)");
            }
            let n = spec::grid_size(&values);
            if n > MAX_CASES {
                bail!("{source}: the grid has {n} cases, more than {MAX_CASES}");
            }
            Ok(spec::points(Plan::Grid, &values, 0, 0))
        }
        plan => {
            let n = file.samples.ok_or_else(|| {
                anyhow!(
                    "{source}: samples: a {} plan needs `samples`, the number of cases",
                    if plan == Plan::Random {
                        "random"
                    } else {
                        "latin-hypercube"
                    }
                )
            })?;
            if n == 0 || n > MAX_CASES {
                bail!("{source}: samples: must be 1..{MAX_CASES}, got {n}");
            }
            Ok(spec::points(plan, &values, n, file.seed.unwrap_or(0)))
        }
    }
}
