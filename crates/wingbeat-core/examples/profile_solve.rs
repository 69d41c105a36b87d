//! Runs the solver on a 20,000-face x 400-frame synthetic wing once, for
//! profiling and memory measurement:
//!
//!     cargo run --release -p wingbeat-core --example profile_solve [faces_nc faces_ns frames] [posed|strip]
//!
//! `WINGBEAT_SIMD=avx2` (or `baseline`) keeps the solver to that
//! instruction set (valgrind, which has no AVX-512, needs it on a
//! processor that has).
use std::time::Instant;

use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::{analyze, analyze_with, DVec3, SolveOptions};

fn main() {
    wingbeat_core::limit_instruction_set_from_env().expect("a valid WINGBEAT_SIMD");
    eprintln!(
        "instruction set: {}",
        wingbeat_core::instruction_set().key()
    );
    let a: Vec<String> = std::env::args().collect();
    let num = |i: usize, d: usize| a.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (nc, ns, frames) = (num(1, 100), num(2, 200), num(3, 400));
    let posed = a.get(4).is_some_and(|s| s == "posed");
    let strip = a.get(4).is_some_and(|s| s == "strip");
    let wing = FlappingWing::blackbird_like(nc, ns, frames).unwrap();
    let mut o = SolveOptions {
        flight_velocity: DVec3::new(4.36, 0.0, 0.0),
        ..SolveOptions::default()
    };
    if strip {
        o.model.preset = wingbeat_core::Preset::ThinPlate;
        o.model.element = wingbeat_core::ElementRule::Strip;
    }
    let t = Instant::now();
    let r = if posed {
        analyze_with(&wing.topology, &wing, wing.timing(), &o, None).unwrap()
    } else {
        let mesh = wing.to_mesh().unwrap();
        // REPEAT=n solves n times and reports the fastest (a shared
        // machine's noise is mostly slow outliers).
        let repeat: usize = std::env::var("REPEAT")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1);
        let mut best = f64::INFINITY;
        let mut r = None;
        for _ in 0..repeat.max(1) {
            let t2 = Instant::now();
            r = Some(analyze(&mesh, &o).unwrap());
            best = best.min(t2.elapsed().as_secs_f64());
        }
        eprintln!(
            "solve only: {best:.5} s ({:.1} ns per face-frame)",
            best * 1e9 / (nc * ns * frames) as f64
        );
        r.unwrap()
    };
    let ff = (nc * ns * frames) as f64;
    let s = t.elapsed().as_secs_f64();
    eprintln!(
        "{} faces x {frames} frames: {s:.3} s, {:.1} M face-frames/s; I_y = {:.6e}",
        nc * ns,
        ff / s / 1e6,
        r.total_impulse().y
    );
}
