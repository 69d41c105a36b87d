use super::*;

fn write(dir: &Path, rel: &str, text: &str) {
    let p = dir.join(rel);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, text).unwrap();
}

fn run(out: &Path, files: &[(&str, &str)]) -> (Manifest, CommitKind) {
    let s = Staged::begin(out, "test").unwrap();
    for (rel, text) in files {
        write(s.dir(), rel, text);
    }
    s.commit().unwrap()
}

fn listing(dir: &Path) -> Vec<String> {
    let (files, _) = walk(dir).unwrap();
    files.iter().map(|f| slashed_for_test(f)).collect()
}

fn slashed_for_test(p: &Path) -> String {
    p.to_string_lossy().replace('\\', "/")
}

#[test]
fn a_rerun_replaces_the_whole_run_and_removes_what_it_no_longer_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let (m1, _) = run(
        &out,
        &[
            ("summary.json", "one"),
            ("report.html", "one"),
            ("case/plots/a.png", "one"),
        ],
    );
    assert_eq!(m1.files.len(), 3);
    let (m2, kind) = run(&out, &[("summary.json", "two")]);
    assert_eq!(kind, CommitKind::Swapped);
    assert_eq!(listing(&out), ["summary.json", MANIFEST]);
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        "two"
    );
    let on_disk = Manifest::read(&out.join(MANIFEST)).unwrap();
    assert_eq!(on_disk, m2);
    on_disk.verify(&out).unwrap();
    assert_ne!(m1.run_id, m2.run_id);
    // Nothing is left beside the directory.
    let beside: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().flatten().collect();
    assert_eq!(beside.len(), 1);
}

#[test]
fn files_wingbeat_did_not_write_are_left_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    run(&out, &[("summary.json", "one"), ("plots/a.png", "one")]);
    write(&out, "notes.txt", "mine");
    write(&out, "plots/mine.png", "mine");
    let (_, kind) = run(&out, &[("summary.json", "two")]);
    assert_eq!(kind, CommitKind::FileByFile);
    assert_eq!(
        listing(&out),
        ["notes.txt", "plots/mine.png", "summary.json", MANIFEST]
    );
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    Manifest::read(&out.join(MANIFEST))
        .unwrap()
        .verify(&out)
        .unwrap();
}

#[test]
fn a_run_that_fails_before_its_commit_leaves_the_previous_one() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let (m1, _) = run(&out, &[("summary.json", "one"), ("forces.csv", "one")]);
    {
        let s = Staged::begin(&out, "test").unwrap();
        write(s.dir(), "summary.json", "half");
        // Dropped without commit: an error half way.
    }
    assert_eq!(Manifest::read(&out.join(MANIFEST)).unwrap(), m1);
    m1.verify(&out).unwrap();
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);
    // A first run that fails leaves no directory behind.
    let fresh = tmp.path().join("fresh");
    drop(Staged::begin(&fresh, "test").unwrap());
    assert!(!fresh.exists());
}

#[test]
fn a_second_run_into_a_held_directory_is_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let first = Staged::begin(&out, "test").unwrap();
    let e = Staged::begin(&out, "test").unwrap_err().to_string();
    assert!(
        e.contains("another wingbeat run is writing into this directory"),
        "{e}"
    );
    assert!(e.contains("results"), "{e}");
    drop(first);
    Staged::begin(&out, "test").unwrap();
}

#[test]
fn what_a_killed_run_left_beside_the_directory_is_removed_by_the_next() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let stale = tmp.path().join(".results.wingbeat-1-000000001-1.tmp");
    write(&stale, "summary.json", "killed");
    let other = tmp.path().join(".other.wingbeat-1-000000001-1.tmp");
    write(&other, "summary.json", "another directory's");
    run(&out, &[("summary.json", "new")]);
    assert!(!stale.exists());
    assert!(other.exists(), "only this --out's leftovers go");
}

#[cfg(unix)]
#[test]
fn links_inside_the_directory_are_replaced_not_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let target = tmp.path().join("precious.csv");
    std::fs::write(&target, "precious").unwrap();
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink(&target, out.join("forces.csv")).unwrap();
    // A link wingbeat did not make: file by file, and the link replaced.
    let (_, kind) = run(&out, &[("forces.csv", "new")]);
    assert_eq!(kind, CommitKind::FileByFile);
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "precious");
    assert!(!std::fs::symlink_metadata(out.join("forces.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    // A linked directory where the run writes one.
    let elsewhere = tmp.path().join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::os::unix::fs::symlink(&elsewhere, out.join("case")).unwrap();
    run(&out, &[("case/summary.json", "new")]);
    assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0);
    assert_eq!(
        std::fs::read_to_string(out.join("case/summary.json")).unwrap(),
        "new"
    );
}

#[test]
fn an_out_that_is_a_file_is_refused_in_words() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    std::fs::write(&out, "a file").unwrap();
    let e = Staged::begin(&out, "test").unwrap_err().to_string();
    assert!(
        e.contains("--out names a file that is not a directory"),
        "{e}"
    );
    assert!(!e.contains("os error"), "{e}");
}

#[test]
fn shown_paths_are_the_final_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let s = Staged::begin(&out, "test").unwrap();
    let p = s.dir().join("case/summary.json");
    assert_eq!(s.shown(&p, s.out()), s.out().join("case/summary.json"));
    assert!(s.out().ends_with("results"));
    // Spelled from the directory as given, which is itself for the staging.
    let given = Path::new("results");
    assert_eq!(s.shown(&p, given), given.join("case/summary.json"));
    assert_eq!(s.shown(s.dir(), given), given);
    assert_eq!(
        s.shown(Path::new("elsewhere"), given),
        Path::new("elsewhere")
    );
}

#[test]
fn a_staging_directory_inside_the_output_commits_file_by_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    run(&out, &[("summary.json", "one"), ("plots/a.png", "one")]);
    let s = Staged::begin_at(&out, "test", false).unwrap();
    assert_eq!(s.dir().parent(), Some(s.out()));
    write(s.dir(), "summary.json", "two");
    let (m, kind) = s.commit().unwrap();
    assert_eq!(kind, CommitKind::FileByFile);
    assert_eq!(listing(&out), ["summary.json", MANIFEST]);
    m.verify(&out).unwrap();
    // What a killed run left inside is cleared by the next.
    let stale = out.join("..wingbeat-1-000000001-1.tmp");
    write(&stale, "summary.json", "killed");
    run(&out, &[("summary.json", "three")]);
    assert!(!stale.exists());
    assert_eq!(listing(&out), ["summary.json", MANIFEST]);
}
