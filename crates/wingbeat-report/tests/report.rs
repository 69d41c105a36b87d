//! The plots and the report, checked by what they contain.

use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::{analyze, DVec3, SolveOptions, Weight};
use wingbeat_formats::results::forces_csv;
use wingbeat_report::figure::Kind;
use wingbeat_report::{analysis_plots, figures, html, render::PALETTE};

fn analysis() -> (wingbeat_core::AnimatedMesh, wingbeat_core::Analysis) {
    let mesh = FlappingWing::blackbird_like(4, 8, 42)
        .unwrap()
        .to_mesh()
        .unwrap();
    let a = analyze(
        &mesh,
        &SolveOptions {
            flight_velocity: DVec3::new(4.36, 0.0, 0.0),
            ..SolveOptions::default()
        },
    )
    .unwrap();
    (mesh, a)
}

const WEIGHT: Weight = Weight {
    mass: 0.043,
    g: 9.81,
};

fn hex(c: plotters::style::RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

#[test]
fn vertical_force_plot_holds_the_csv_values_and_labels_its_axes() {
    let (_, a) = analysis();
    let fig = figures::vertical_by_term(&a);
    assert_eq!(fig.series.len(), 4);
    // Every plotted point is the CSV's value at that frame.
    let csv = forces_csv(&a);
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    let columns = [6, 9, 12, 15]; // lift_y, drag_y, added_mass_y, rotational_y
    for (s, &col) in fig.series.iter().zip(&columns) {
        assert_eq!(s.points.len(), rows.len());
        for (p, r) in s.points.iter().zip(&rows) {
            assert!((p.0 - r[1] * 1e3).abs() < 1e-9, "time in ms");
            assert_eq!(p.1, r[col], "{}", s.name);
        }
    }
    let svg = wingbeat_report::render::svg(&fig).unwrap();
    for label in [
        "time (ms)",
        "vertical force (N)",
        "translational lift",
        "drag",
        "added mass",
        "rotational lift",
        "downstroke",
    ] {
        assert!(svg.contains(label), "SVG lacks `{label}`");
    }
    // One line (and one legend mark) per series, each in its own colour.
    for c in &PALETTE[..4] {
        let n = svg.matches(&format!("stroke=\"{}\"", hex(*c))).count();
        assert_eq!(n, 2, "series colour {} appears {n} times", hex(*c));
    }
    assert_eq!(
        svg.matches(&format!("stroke=\"{}\"", hex(PALETTE[4])))
            .count(),
        0
    );
}

#[test]
fn downstroke_band_spans_the_downstroke_frames() {
    let (_, a) = analysis();
    let bands = figures::downstroke_bands(&a);
    assert_eq!(bands.len(), 1, "{bands:?}");
    let down: Vec<f64> = a
        .frames
        .iter()
        .filter(|f| f.downstroke)
        .map(|f| f.time * 1e3)
        .collect();
    assert_eq!(bands[0], (down[0], *down.last().unwrap()));
    // Contiguous: every frame between the ends is downstroke.
    assert_eq!(
        down.len(),
        a.frames
            .iter()
            .filter(|f| f.time * 1e3 >= bands[0].0 && f.time * 1e3 <= bands[0].1)
            .count()
    );
    let fig = figures::total_force(&a);
    assert_eq!(fig.bands, bands);
}

#[test]
fn shares_are_bars_that_sum_to_one_hundred() {
    let (_, a) = analysis();
    let fig = figures::term_shares(&a);
    assert!(matches!(&fig.kind, Kind::Bars { categories } if categories.len() == 4));
    let total: f64 = fig.series[0].points.iter().map(|p| p.1).sum();
    assert!((total - 100.0).abs() < 1e-9);
}

#[test]
fn pngs_decode_and_are_not_blank() {
    let (mesh, a) = analysis();
    let plots = analysis_plots(&a, (&mesh).into(), Some(WEIGHT), None, a.flight_velocity).unwrap();
    assert!(plots.len() >= 10);
    for p in &plots {
        let img = image::load_from_memory(&p.png).unwrap().to_rgb8();
        let colours: std::collections::HashSet<[u8; 3]> = img.pixels().map(|px| px.0).collect();
        let non_white = img.pixels().filter(|px| px.0 != [255, 255, 255]).count();
        assert!(colours.len() > 5, "{}: {} colours", p.key, colours.len());
        assert!(
            non_white > 2000,
            "{}: only {non_white} non-white pixels",
            p.key
        );
    }
}

#[test]
fn report_is_self_contained_html_with_every_plot() {
    let (mesh, a) = analysis();
    let plots = analysis_plots(&a, (&mesh).into(), Some(WEIGHT), None, a.flight_velocity).unwrap();
    let summary = wingbeat_core::summary::Summary::new(
        &a,
        &wingbeat_core::ForceModel::default(),
        &wingbeat_core::summary::RunInfo {
            source: "test wing <synthetic>".into(),
            weight: Some(WEIGHT),
            assumptions: vec!["mass assumed".into()],
            ..Default::default()
        },
    );
    let page = html::report("test", Some(&summary), None, &plots);
    assert!(page.starts_with("<!DOCTYPE html>") && page.trim_end().ends_with("</html>"));
    assert_eq!(page.matches("<figure").count(), plots.len());
    assert_eq!(page.matches("</figure>").count(), plots.len());
    assert_eq!(page.matches("<svg").count(), plots.len());
    for p in &plots {
        assert!(page.contains(&format!("id=\"{}\"", p.key)), "{}", p.key);
    }
    // Nothing to fetch: no links, scripts, images by address or CSS urls.
    for bad in ["src=", "href=", "url(", "<script", "<link", "@import"] {
        assert!(!page.contains(bad), "report contains `{bad}`");
    }
    assert!(
        page.contains("test wing &lt;synthetic&gt;"),
        "text is escaped"
    );
    assert!(page.contains("mass assumed"));
    // Tags balance for the elements we write.
    for tag in ["table", "tr", "ul", "li", "h1", "h2", "div"] {
        assert_eq!(
            page.matches(&format!("<{tag}>")).count() + page.matches(&format!("<{tag} ")).count(),
            page.matches(&format!("</{tag}>")).count(),
            "<{tag}>"
        );
    }
}

#[test]
fn plots_of_a_wing_a_thousand_times_too_large_draw() {
    // A wing in millimetres read as metres: its area is about 1e4 m^2 and
    // constant to rounding. Its axis must be padded as a flat series, not
    // stretched over a few units in the last place (where the plotting
    // crate's tick arithmetic overflowed).
    let (mesh, _) = analysis();
    let big = mesh.map_positions(|p| p * 1000.0);
    let a = analyze(
        &big,
        &SolveOptions {
            flight_velocity: DVec3::new(4360.0, 0.0, 0.0),
            ..SolveOptions::default()
        },
    )
    .unwrap();
    for fig in figures::analysis_figures(&a, &big.topology, Some(WEIGHT)) {
        let (y0, y1) = fig.y_range();
        let size = y0.abs().max(y1.abs());
        assert!(y1 - y0 > 1e-9 * size, "{}: {y0}..{y1}", fig.title);
    }
    let plots = analysis_plots(
        &a,
        (&big).into(),
        Some(WEIGHT),
        None,
        DVec3::new(4360.0, 0.0, 0.0),
    )
    .unwrap();
    assert!(!plots.is_empty());
}

#[test]
fn plots_of_a_wing_held_in_single_precision_draw() {
    // A rigid wing whose positions went through 32 bits (a point cache, a
    // baked USD stage): its area wobbles by a few parts in 1e8. Drawn over
    // so narrow a range, the zero line fell some 1e9 pixels off the chart,
    // past the plotting crate's integer pixels.
    let (mesh, _) = analysis();
    let single = mesh.map_positions(|p| p.as_vec3().as_dvec3());
    let a = analyze(
        &single,
        &SolveOptions {
            flight_velocity: DVec3::new(4.36, 0.0, 0.0),
            ..SolveOptions::default()
        },
    )
    .unwrap();
    let plots = analysis_plots(
        &a,
        (&single).into(),
        Some(WEIGHT),
        None,
        DVec3::new(4.36, 0.0, 0.0),
    )
    .unwrap();
    assert!(!plots.is_empty());
}

#[test]
fn a_dense_mesh_is_drawn_by_its_outline_and_a_large_drawing_goes_in_as_an_image() {
    // 4,100 faces: over the limit, so the snapshots draw each frame's
    // outline, a few lines, not every face.
    let mesh = FlappingWing::blackbird_like(41, 100, 4)
        .unwrap()
        .to_mesh()
        .unwrap();
    let a = analyze(&mesh, &SolveOptions::default()).unwrap();
    let plots = analysis_plots(&a, (&mesh).into(), None, None, DVec3::ZERO).unwrap();
    let snap = plots.iter().find(|p| p.key == "snapshots").unwrap();
    assert!(snap.svg.contains("outlines (4100 faces)"));
    assert!(snap.svg.len() < 100_000, "{} bytes", snap.svg.len());
    // The small wing's snapshots draw its faces.
    let (small, b) = analysis();
    let plots = analysis_plots(&b, (&small).into(), None, None, DVec3::ZERO).unwrap();
    let snap_small = plots.iter().find(|p| p.key == "snapshots").unwrap();
    assert!(!snap_small.svg.contains("outlines"));
    // A drawing of more than 2 MB goes into the page as its PNG.
    let mut huge = snap_small.clone();
    huge.svg = format!("<svg>{}</svg>", " ".repeat(3_000_000));
    let page = html::report("test", None, None, &[snap_small.clone(), huge]);
    assert_eq!(page.matches("<svg").count(), 1);
    assert_eq!(page.matches("<img src=\"data:image/png;base64,").count(), 1);
    assert!(page.contains("the drawing, plots/snapshots.svg, is 3 MB"));
    assert!(page.len() < 1_000_000);
}
