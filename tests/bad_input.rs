//! Bad input never panics: every file in `tests/bad_scenes/` must fail to load with an error
//! that names the file and the line given in its header (`# line: N`) and contains the text
//! of `# expect: …`; the `lancer` binary must exit non-zero with that message, and no panic.

use std::path::{Path, PathBuf};
use std::process::Command;

struct Case {
    path: PathBuf,
    expect: String,
    line: usize,
}

fn cases() -> Vec<Case> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_scenes");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let text = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
        let mut lines = text.lines();
        let expect = lines
            .next()
            .and_then(|l| l.strip_prefix("# expect:"))
            .unwrap_or_else(|| panic!("{path:?}: no '# expect:' header"));
        let line = lines
            .next()
            .and_then(|l| l.strip_prefix("# line:"))
            .unwrap_or_else(|| panic!("{path:?}: no '# line:' header"));
        out.push(Case {
            expect: expect.trim().to_string(),
            line: line.trim().parse().unwrap(),
            path,
        });
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    assert!(out.len() >= 30, "the corpus has {} files", out.len());
    out
}

#[test]
fn every_broken_scene_gives_a_located_error() {
    for case in cases() {
        let err = match lancer::scene::load_file(&case.path) {
            Ok(_) => panic!("{:?} loaded, but it is broken", case.path),
            Err(e) => e,
        };
        let text = err.to_string();
        let name = case.path.file_name().unwrap().to_str().unwrap();
        assert_eq!(err.line(), Some(case.line), "{name}: wrong line in\n{text}");
        assert!(
            text.contains(&format!("{name}:{}:", case.line)),
            "{name}: no file:line in\n{text}"
        );
        assert!(
            text.contains(&case.expect),
            "{name}: expected '{}' in\n{text}",
            case.expect
        );
    }
}

#[test]
fn the_cli_reports_errors_without_panicking() {
    let exe = env!("CARGO_BIN_EXE_lancer");
    for case in cases() {
        let out_png = std::env::temp_dir().join("lancer-bad-input.png");
        for sub in ["render", "info"] {
            let mut cmd = Command::new(exe);
            cmd.arg(sub).arg(&case.path);
            if sub == "render" {
                cmd.arg("-o").arg(&out_png);
            }
            let out = cmd.output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(!stderr.contains("panicked"), "{:?} {sub}: panic:\n{stderr}", case.path);
            assert_eq!(
                out.status.code(),
                Some(1),
                "{:?} {sub}: exit status {:?}",
                case.path,
                out.status
            );
            assert!(stderr.starts_with("error: "), "{:?} {sub}: {stderr}", case.path);
            assert!(
                stderr.contains(&format!(":{}:", case.line)),
                "{:?} {sub}: {stderr}",
                case.path
            );
        }
    }
}

#[test]
fn missing_files_and_bad_options_are_errors() {
    let exe = env!("CARGO_BIN_EXE_lancer");
    let out = Command::new(exe)
        .args(["render", "/nonexistent/scene.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("cannot read /nonexistent/scene.toml"), "{stderr}");
    // The OS error once, not once per level of the error chain.
    assert_eq!(stderr.matches("os error").count(), 1, "{stderr}");
    let good = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/example.toml");
    for args in [
        vec!["--spp", "0"],
        vec!["--width", "0"],
        vec!["--threads", "0"],
        vec!["-o", "image.jpg"],
        vec!["--exposure", "nan"],
        vec!["--width", "16384", "--height", "16384"],
    ] {
        let out = Command::new(exe)
            .arg("render")
            .arg(&good)
            .args(&args)
            .arg("--quiet")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_ne!(out.status.code(), Some(0), "{args:?} was accepted");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn an_unwritable_output_fails_before_the_render() {
    // The image would be lost after the whole render: the folder is checked first, so the
    // render (whose statistics would be written after it) never starts.
    let exe = env!("CARGO_BIN_EXE_lancer");
    let good = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box.toml");
    let dir = std::env::temp_dir().join(format!("lancer-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stats = dir.join("stats.json");
    let read_only = dir.join("read-only.png");
    std::fs::write(&read_only, b"an earlier image").unwrap();
    let mut perms = std::fs::metadata(&read_only).unwrap().permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&read_only, perms).unwrap();
    // (root may write read-only files: that case is then skipped.)
    let root_writes = std::fs::OpenOptions::new().write(true).open(&read_only).is_ok();
    for (output, expected) in [
        (dir.join("missing/image.png"), "does not exist"),
        (dir.join("folder.png"), "is a folder"),
        (read_only.clone(), "denied"),
    ] {
        if expected == "is a folder" {
            std::fs::create_dir_all(&output).unwrap();
        }
        if expected == "denied" && root_writes {
            continue;
        }
        let out = Command::new(exe)
            .arg("render")
            .arg(&good)
            .args(["--spp", "1", "--width", "8", "--height", "8", "--quiet", "--stats-json"])
            .arg(&stats)
            .arg("-o")
            .arg(&output)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("cannot write") && stderr.contains(expected), "{stderr}");
        assert!(!stats.exists(), "{expected}: it rendered first");
    }
    // A writable folder leaves no probe file behind.
    let out = Command::new(exe)
        .arg("render")
        .arg(&good)
        .args(["--spp", "1", "--width", "8", "--height", "8", "--quiet", "-o"])
        .arg(dir.join("ok.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(names, ["folder.png", "ok.png", "read-only.png"]);
    // A stats file that cannot be written is found before the render too.
    let out = Command::new(exe)
        .arg("render")
        .arg(&good)
        .args([
            "--spp",
            "1",
            "--width",
            "8",
            "--height",
            "8",
            "--quiet",
            "--stats-json",
            "/nonexistent/dir/s.json",
            "-o",
        ])
        .arg(std::env::temp_dir().join(format!("lancer-out-{}.png", std::process::id())))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("cannot write /nonexistent/dir/s.json"), "{stderr}");
}
