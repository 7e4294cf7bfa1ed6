//! The kitchen domain and stream files load into the solver.

#[test]
fn kitchen_domain_and_streams_compile() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/kitchen");
    let d = std::fs::read_to_string(format!("{dir}/domain.pddl")).expect("domain");
    let s = std::fs::read_to_string(format!("{dir}/stream.pddl")).expect("streams");
    let domain = pddl::parse_domain("domain.pddl", &d).expect("kitchen domain parses");
    let streams = pddl::parse_stream_file("stream.pddl", &s).expect("kitchen streams parse");
    assert_eq!(streams.streams.len(), 14);
    tamp::Solver::new(domain, &streams, tamp::Settings::default()).expect("every stream compiles");
}
