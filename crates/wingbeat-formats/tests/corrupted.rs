//! Corrupted inputs to every reader: each must give a result whose numbers
//! are all finite, or an error that names the file, and never panic.
//! Deterministic sweeps (each byte or character replaced by a few hostile
//! values, and every truncation), so a failure is reproducible.

mod common;

use std::path::Path;

use wingbeat_formats::{coefficients, marker_files, mdd, obj, pc2, scenario};

/// Every text obtained from `good` by replacing one character with one of a
/// few that break numbers, separators and lines, and every prefix.
fn text_variants(good: &str) -> Vec<String> {
    let chars: Vec<char> = good.chars().collect();
    let mut out = Vec::new();
    for i in 0..chars.len() {
        for c in ['\0', '-', 'e', '9', ' ', '\n', ',', '/', 'n', '.'] {
            let mut v = chars.clone();
            v[i] = c;
            out.push(v.into_iter().collect());
        }
    }
    for n in 0..chars.len() {
        out.push(chars[..n].iter().collect());
    }
    // Huge and tiny magnitudes, and non-numbers, in place of each number.
    for bad in [
        "1e400",
        "-1e400",
        "nan",
        "inf",
        "1e-400",
        "99999999999999999999",
    ] {
        out.push(replace_numbers(good, bad));
    }
    out
}

/// `good` with the first number on every line replaced by `bad` (so that
/// a reader that stops at the first bad value meets it early, and one that
/// skips columns meets it somewhere).
fn replace_numbers(good: &str, bad: &str) -> String {
    good.lines()
        .map(|l| match l.find(|c: char| c.is_ascii_digit()) {
            Some(s) => {
                let e = l[s..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                    .map_or(l.len(), |e| s + e);
                format!("{}{bad}{}", &l[..s], &l[e..])
            }
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every byte string obtained from `good` by setting one byte (every third)
/// to one of a few values, and every seventh prefix.
fn byte_variants(good: &[u8]) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for i in (0..good.len()).step_by(3) {
        for v in [0u8, 0xff, 0x7f, 0x80] {
            let mut b = good.to_vec();
            b[i] = v;
            out.push(b);
        }
    }
    for n in (0..good.len()).step_by(7) {
        out.push(good[..n].to_vec());
    }
    out
}

fn file() -> &'static Path {
    Path::new("corrupt.input")
}

/// An error from a reader names the file it was given.
fn names_file(e: &impl std::fmt::Display) {
    let s = e.to_string();
    assert!(
        s.contains("corrupt.input"),
        "error does not name the file: {s}"
    );
}

#[test]
fn corrupted_obj_frames() {
    let good = "# a wing\no wing\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0.5 1\n\
                g panel_a\nf 1 2 3 4\ng panel_b\nf 1/1 3/2/3 4//1\nvt 0 1\n";
    for t in text_variants(good) {
        match obj::parse(&t, file()) {
            Ok(f) => {
                assert!(f.vertices.iter().all(|v| v.is_finite()), "{t:?}");
                for face in &f.faces {
                    assert!(face.len() >= 3, "{t:?}");
                    assert!(
                        face.iter().all(|&i| (i as usize) < f.vertices.len()),
                        "{t:?}"
                    );
                }
            }
            Err(e) => names_file(&e),
        }
    }
}

/// A later frame of a sequence is read for its vertices against the first
/// frame's polygons: whatever the damage, the outcome agrees with a whole
/// read's (the same vertices where the polygons match, the same error
/// where it finds one first), and never panics.
#[test]
fn corrupted_later_obj_frames() {
    let good = "# a wing\no wing\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0.5 1\n\
                g panel_a\nf 1 2 3 4\ng panel_b\nf 1/1 3/2/3 4//1\nvt 0 1\n";
    let reference = obj::parse(good, file()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("corrupt.input");
    for t in text_variants(good) {
        std::fs::write(&path, &t).unwrap();
        let whole = obj::parse(&t, &path);
        match (obj::read_matching(&path, &reference), whole) {
            (Ok(Some(v)), Ok(f)) => {
                assert_eq!(f.faces, reference.faces, "{t:?}");
                assert_eq!(v, f.vertices, "{t:?}");
            }
            (Ok(None), Ok(f)) => assert_ne!(f.faces, reference.faces, "{t:?}"),
            // A polygon unlike the first frame's came before the error.
            (Ok(None), Err(_)) => {}
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{t:?}"),
            (a, b) => panic!("{t:?}: read_matching {a:?}, parse {b:?}"),
        }
    }
}

/// A damaged frame in the middle of a sequence read frame by frame as the
/// solver asks: finite results where reading it whole succeeds, and where
/// reading it whole fails, the same error, kept for the caller; never a
/// panic.
#[test]
fn corrupted_frames_of_a_streamed_obj_sequence() {
    let good = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0.5 1\ng panel_a\nf 1 2 3 4\n";
    let moved = |dy: f64| {
        format!(
            "v 0 {dy} 0\nv 1 {dy} 0\nv 1 {dy} 1\nv 0 {} 1\ng panel_a\nf 1 2 3 4\n",
            0.5 + dy
        )
    };
    let dir = tempfile::tempdir().unwrap();
    for k in [0, 1, 3] {
        std::fs::write(
            dir.path().join(format!("wing_{k}.obj")),
            moved(0.01 * k as f64),
        )
        .unwrap();
    }
    let load = metres_at_100_fps();
    let o = forward_flight();
    for t in text_variants(good) {
        std::fs::write(dir.path().join("wing_2.obj"), &t).unwrap();
        let held = wingbeat_formats::sequence::read_obj_sequence(dir.path(), &load);
        let (topology, frames) = wingbeat_formats::sequence::open_obj_sequence(dir.path(), &load)
            .expect("the first frame is whole");
        let streamed = wingbeat_core::analyze_with(&topology, &frames, load.timing, &o, None);
        match (held, streamed) {
            (Ok(mesh), Ok(a)) => {
                assert!(frames.take_failure().is_none(), "{t:?}");
                assert!(a.total_impulse().is_finite(), "{t:?}");
                let b = wingbeat_core::analyze_with(&mesh.topology, &mesh, mesh.timing, &o, None);
                assert_eq!(a.total_impulse(), b.unwrap().total_impulse(), "{t:?}");
            }
            (Err(h), Err(_)) => {
                let f = frames.take_failure().expect("the bad frame is kept");
                assert_eq!(f.to_string(), h.to_string(), "{t:?}");
                assert!(f.to_string().contains("wing_2.obj"), "{f}");
            }
            (Ok(_), Err(e)) => panic!("{t:?}: held read, streamed refused ({e})"),
            (Err(h), Ok(_)) => panic!("{t:?}: held refused ({h}), streamed analysed"),
        }
    }
}

#[test]
fn corrupted_coefficient_tables() {
    let good = "alpha_deg,cl,cd\n0,0,0.05\n15,0.8,0.2\n45,1.6,1.5\n90,0,3\n";
    for t in text_variants(good) {
        match coefficients::parse_table(&t, file()) {
            Ok(table) => {
                for k in 0..=180 {
                    let a = (k as f64 - 90.0).to_radians();
                    let (cl, cd) = table.eval(a);
                    assert!(cl.is_finite() && cd.is_finite(), "{t:?} at {k}");
                }
            }
            Err(e) => names_file(&e),
        }
    }
}

#[test]
fn corrupted_marker_csvs() {
    let good = "time,wrist_x,wrist_y,wrist_z,tip_x,tip_y,tip_z\n\
                0,0.1,0.2,0.3,0.4,0.5,0.6\n0.01,0.1,0.2,,0.4,0.5,0.6\n\
                0.02,0.1,0.25,0.3,0.45,0.5,0.6\n";
    for t in text_variants(good) {
        for fps in [None, Some(100.0)] {
            match marker_files::parse_csv(&t, file(), fps) {
                Ok(s) => {
                    assert!(s.dt.is_finite() && s.dt > 0.0, "{t:?}");
                    // Untracked samples are NaN by design; the rest finite.
                    assert!(s.data.iter().all(|p| p.is_finite() || p.is_nan()), "{t:?}");
                }
                Err(e) => names_file(&e),
            }
        }
    }
}

#[test]
fn corrupted_dltdv_files() {
    let good =
        "pt1_X,pt1_Y,pt1_Z,pt2_X,pt2_Y,pt2_Z\n0.1,0.2,0.3,NaN,NaN,NaN\n0.1,0.2,0.3,0.4,0.5,0.6\n";
    let names = vec!["wrist".to_string()];
    for t in text_variants(good) {
        match marker_files::parse_dltdv(&t, file(), &names, 100.0) {
            Ok(s) => assert!(s.data.iter().all(|p| p.is_finite() || p.is_nan()), "{t:?}"),
            Err(e) => names_file(&e),
        }
    }
}

#[test]
fn corrupted_outlines() {
    let good = "r_m,leading_edge_m,trailing_edge_m\n0,0.02,-0.04\n0.1,0.02,-0.05\n0.2,0.0,-0.02\n";
    for t in text_variants(good) {
        match scenario::parse_outline(&t, file()) {
            Ok(st) => assert!(
                st.iter().all(|s| s.r.is_finite()
                    && s.leading_edge.is_finite()
                    && s.trailing_edge.is_finite()),
                "{t:?}"
            ),
            Err(e) => names_file(&e),
        }
    }
}

#[test]
fn corrupted_point_caches() {
    let (points, samples) = (3usize, 4usize);
    let mut good = b"POINTCACHE2\0".to_vec();
    good.extend(1i32.to_le_bytes());
    good.extend((points as i32).to_le_bytes());
    good.extend(0f32.to_le_bytes());
    good.extend(1f32.to_le_bytes());
    good.extend((samples as i32).to_le_bytes());
    for k in 0..samples * points * 3 {
        good.extend((k as f32 * 0.01).to_le_bytes());
    }
    // A NaN in the data is refused, naming the sample and point.
    let mut nan = good.clone();
    let at = 32 + 12 * (points + 2) + 4;
    nan[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    let e = pc2::parse(&nan, file()).unwrap_err().to_string();
    assert!(
        e.contains("sample 1, point 2: coordinate is not finite"),
        "{e}"
    );
    // A header whose sizes overflow is refused, not allocated.
    let mut huge = good.clone();
    huge[16..20].copy_from_slice(&i32::MAX.to_le_bytes());
    huge[28..32].copy_from_slice(&i32::MAX.to_le_bytes());
    names_file(&pc2::parse(&huge, file()).unwrap_err());
    for b in byte_variants(&good) {
        match pc2::parse(&b, file()) {
            Ok((frames, n, pos)) => {
                assert_eq!(pos.len(), frames * n);
                assert!(pos.iter().all(|p| p.is_finite()));
            }
            Err(e) => names_file(&e),
        }
    }
    // The same variants as files, opened and analysed frame by frame.
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("base.obj");
    std::fs::write(&base, "v 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 3\n").unwrap();
    let path = dir.path().join("corrupt.input");
    let load = metres_at_100_fps();
    for b in byte_variants(&good) {
        std::fs::write(&path, &b).unwrap();
        match pc2::open(&path, &base, &load) {
            Ok((topology, cache)) => streamed_is_finite_or_refused(&topology, &cache, load.timing),
            Err(e) => names_file(&e),
        }
    }
}

/// Files in metres and wingbeat's axes, a periodic clip at 100 frames/s.
fn metres_at_100_fps() -> wingbeat_formats::sequence::LoadOptions {
    wingbeat_formats::sequence::LoadOptions {
        scale: 1.0,
        flip_normals: false,
        axes: wingbeat_core::AxisMap::IDENTITY,
        allow_gaps: false,
        timing: wingbeat_core::Timing {
            dt: 0.01,
            periodic: true,
        },
    }
}

/// The solver's defaults in flight at 1 m/s along x.
fn forward_flight() -> wingbeat_core::SolveOptions {
    wingbeat_core::SolveOptions {
        flight_velocity: wingbeat_core::DVec3::new(1.0, 0.0, 0.0),
        ..Default::default()
    }
}

/// A cache analysed frame by frame gives finite results or an error, and
/// never a panic.
fn streamed_is_finite_or_refused(
    topology: &wingbeat_core::Topology,
    cache: &wingbeat_formats::cache::CacheFile,
    timing: wingbeat_core::Timing,
) {
    let o = forward_flight();
    match wingbeat_core::analyze_with(topology, cache, timing, &o, None) {
        Ok(a) => {
            assert!(cache.take_failure().is_none());
            assert!(a.total_impulse().is_finite());
            assert!(a.frames.iter().all(|f| f.forces.total().is_finite()));
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

#[test]
fn corrupted_mdd_caches() {
    // A quad of 4 points over 3 frames (times 0, 0.01, 0.02), and its base OBJ.
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("base.obj");
    std::fs::write(&base, "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 2 3 4\n").unwrap();
    let (points, frames) = (4usize, 3usize);
    let mut good = Vec::new();
    good.extend((frames as i32).to_be_bytes());
    good.extend((points as i32).to_be_bytes());
    for k in 0..frames {
        good.extend((k as f32 * 0.01).to_be_bytes());
    }
    for k in 0..frames * points * 3 {
        good.extend(((k % 12) as f32 * 0.1 + (k / 12) as f32 * 0.01).to_be_bytes());
    }
    let path = dir.path().join("corrupt.input");
    let options = mdd::MddOptions {
        scale: 1.0,
        flip_normals: false,
        axes: mdd::mdd_axes(),
        dt: None,
        periodic: false,
    };
    std::fs::write(&path, &good).unwrap();
    let (mesh, info) = mdd::read(&path, &base, &options).unwrap();
    assert_eq!((mesh.frame_count(), info.frames), (3, 3));
    assert!((mesh.timing.dt - 0.01).abs() < 1e-9);
    // A NaN in the data is refused, naming the frame and point.
    let mut nan = good.clone();
    let at = 8 + 4 * frames + 12 * (points + 2) + 4;
    nan[at..at + 4].copy_from_slice(&f32::NAN.to_be_bytes());
    std::fs::write(&path, &nan).unwrap();
    let e = mdd::read(&path, &base, &options).unwrap_err().to_string();
    assert!(
        e.contains("sample 1, point 2: coordinate is not finite"),
        "{e}"
    );
    // Too few frames is said as such (not as uneven frame times).
    let mut one = Vec::new();
    one.extend(1i32.to_be_bytes());
    one.extend((points as i32).to_be_bytes());
    one.extend(0f32.to_be_bytes());
    one.extend(&good[8 + 4 * frames..8 + 4 * frames + 12 * points]);
    std::fs::write(&path, &one).unwrap();
    let e = mdd::read(&path, &base, &options).unwrap_err().to_string();
    assert!(e.contains("has 1 frame(s); at least 3 are needed"), "{e}");
    // A header whose sizes overflow is refused, not allocated.
    let mut huge = good.clone();
    huge[..8].copy_from_slice(&[0x7f, 0xff, 0xff, 0xff, 0x7f, 0xff, 0xff, 0xff]);
    std::fs::write(&path, &huge).unwrap();
    names_file(&mdd::read(&path, &base, &options).unwrap_err());
    for b in byte_variants(&good) {
        std::fs::write(&path, &b).unwrap();
        match mdd::open(&path, &base, &options) {
            Ok((topology, cache, timing, _)) => {
                streamed_is_finite_or_refused(&topology, &cache, timing)
            }
            Err(e) => names_file(&e),
        }
        match mdd::read(&path, &base, &options) {
            Ok((mesh, _)) => {
                assert!(mesh.timing.dt > 0.0 && mesh.timing.dt.is_finite());
                assert!((0..mesh.frame_count())
                    .all(|k| mesh.positions(k).iter().all(|p| p.is_finite())));
            }
            Err(e) => names_file(&e),
        }
    }
}

#[test]
fn corrupted_c3d_files() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("good.c3d");
    common::write_c3d(&path, &["wrist", "tip"], 4, |k, _| {
        ([k as f32, 1.0, 2.0], 0.5)
    });
    let good = std::fs::read(&path).unwrap();
    let bad = tmp.path().join("corrupt.input");
    let mut reader_failed = 0;
    for b in byte_variants(&good) {
        std::fs::write(&bad, &b).unwrap();
        match marker_files::read_c3d(&bad) {
            Ok(s) => {
                assert!(s.dt.is_finite() && s.dt > 0.0);
                assert!(s.data.iter().all(|p| p.is_finite() || p.is_nan()));
            }
            Err(e) => {
                names_file(&e);
                if e.to_string().contains("the C3D reader failed on it") {
                    reader_failed += 1;
                }
            }
        }
    }
    // Some of these reach a place where c3dio itself panics (0.8.0 does);
    // that they are errors here is what the guard is for.
    assert!(reader_failed > 0, "no variant reached a panic in c3dio");
}

/// A header whose point count and frame range claim more data than the
/// file holds (as a fuzzer found) would make c3dio ask for tens of
/// gigabytes, which ends the process: it is refused first, by name, in
/// either byte order, and a header that fits still reads.
#[test]
fn a_c3d_header_claiming_more_than_the_file_holds_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("good.c3d");
    common::write_c3d(&path, &["wrist", "tip"], 4, |k, _| {
        ([k as f32, 1.0, 2.0], 0.5)
    });
    let good = std::fs::read(&path).unwrap();
    assert_eq!(marker_files::read_c3d(&path).unwrap().data.len(), 8);
    let bad = tmp.path().join("corrupt.input");
    for (points, last) in [([0xff, 0xff], [0xff, 0xff]), ([0x00, 0x7f], [0x00, 0x7f])] {
        let mut b = good.clone();
        b[2..4].copy_from_slice(&points);
        b[8..10].copy_from_slice(&last);
        std::fs::write(&bad, &b).unwrap();
        let e = marker_files::read_c3d(&bad).unwrap_err().to_string();
        names_file(&e);
        assert!(
            e.contains("the C3D header claims") && e.contains("damaged"),
            "{e}"
        );
    }
}
