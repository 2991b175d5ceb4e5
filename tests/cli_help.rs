//! `lancer --help` and every subcommand's help name a page of docs/ that exists.

#[test]
fn every_help_names_an_existing_docs_page() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for sub in [
        None,
        Some("render"),
        Some("info"),
        Some("convert"),
        Some("radiosity"),
        Some("merge"),
        Some("bench-trace"),
        Some("bench-implicit"),
        Some("phantom"),
    ] {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_lancer"));
        c.args(sub).arg("--help");
        let out = c.output().unwrap();
        assert!(out.status.success(), "{sub:?}");
        let text = String::from_utf8_lossy(&out.stdout);
        let pages: Vec<&str> = text
            .split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
            .filter_map(|w| w.strip_suffix('.').or(Some(w)))
            .filter(|w| w.starts_with("docs/") && w.ends_with(".md"))
            .collect();
        assert!(!pages.is_empty(), "{sub:?}: the help names no docs page:\n{text}");
        for p in pages {
            assert!(
                root.join(p).is_file(),
                "{sub:?}: the help names {p}, which does not exist"
            );
        }
    }
}
