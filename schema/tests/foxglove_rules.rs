//! Foxglove decodes FlatBuffers from the binary schema but handles neither unions nor fixed-size
//! arrays: the schemas must not use them (DESIGN §8).

#[test]
fn schemas_use_no_unions_and_no_fixed_size_arrays() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fbs");
    let mut files = 0;
    for entry in std::fs::read_dir(&dir).expect("schema/fbs") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "fbs") {
            continue;
        }
        files += 1;
        let text = std::fs::read_to_string(&path).expect("read");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or_default();
            let at = format!("{}:{}", path.display(), n + 1);
            assert!(
                !code.split_whitespace().any(|w| w == "union"),
                "{at}: unions cannot be decoded by Foxglove; use a table with optional fields"
            );
            // A fixed-size array is `[type:N]`.
            let fixed = code.split('[').skip(1).any(|rest| {
                rest.split(']')
                    .next()
                    .and_then(|inner| inner.split(':').nth(1))
                    .is_some_and(|n| n.trim().chars().all(|c| c.is_ascii_digit()))
            });
            assert!(
                !fixed,
                "{at}: fixed-size arrays cannot be decoded by Foxglove; use a vector or a struct"
            );
        }
    }
    assert_eq!(files, 15, "one common file and fourteen messages");
}
