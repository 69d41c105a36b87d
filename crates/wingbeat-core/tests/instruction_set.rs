//! Limiting the solver's instruction set (a process-wide setting, so in a
//! test binary of its own): each narrower path is taken and gives the
//! widest path's forces to rounding.

use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::{
    analyze, instruction_set, limit_instruction_set, DVec3, InstructionSet, SolveOptions,
};

#[test]
fn a_limited_solver_uses_the_narrower_path_and_agrees() {
    let mesh = FlappingWing::blackbird_like(8, 20, 40)
        .unwrap()
        .to_mesh()
        .unwrap();
    let o = SolveOptions {
        flight_velocity: DVec3::new(4.36, 0.0, 0.0),
        ..SolveOptions::default()
    };
    let widest = instruction_set();
    let reference = analyze(&mesh, &o).unwrap().total_impulse();
    for set in [
        InstructionSet::Baseline,
        InstructionSet::Avx2,
        InstructionSet::Avx512,
    ] {
        limit_instruction_set(Some(set));
        let used = instruction_set();
        assert!(used <= set, "{used:?} above the limit {set:?}");
        assert_eq!(
            used,
            set.min(widest),
            "the widest allowed that the processor has"
        );
        let i = analyze(&mesh, &o).unwrap().total_impulse();
        assert!(
            (i - reference).length() <= 1e-12 * reference.length(),
            "{set:?}: {i} against {reference}"
        );
    }
    limit_instruction_set(None);
    assert_eq!(instruction_set(), widest);
    assert_eq!(InstructionSet::from_key("avx2"), Some(InstructionSet::Avx2));
    assert_eq!(InstructionSet::from_key("sse"), None);
}
