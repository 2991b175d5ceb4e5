//! Every scene shipped in `scenes/` loads and renders, and the built-in scene is the file.

mod common;
use common::*;

#[test]
fn shipped_scenes_load_and_render() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let mut s = lancer::scene::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        s.set_resolution(32, 24);
        let film = render_scene(&s, 2, 0, 0);
        let mean = film.mean();
        assert!(
            mean.is_finite() && mean.max_component() > 0.01,
            "{path:?} renders black: {mean:?}"
        );
        assert_eq!(film.rejected, 0, "{path:?} produced non-finite samples");
        count += 1;
    }
    assert!(count >= 2);
}

#[test]
fn the_builtin_scene_is_the_cornell_file() {
    let file =
        std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.toml")).unwrap();
    assert_eq!(file, lancer::scene::builtin::CORNELL);
    let s = lancer::scene::builtin::cornell().unwrap();
    // A Cornell-style box: 5 walls + the light rectangle + 6 cube faces + 2 spheres; one point
    // light and one area light.
    assert_eq!(s.shapes.len(), 14);
    assert_eq!(s.lights.len(), 2);
}

#[test]
fn the_cli_renders_the_default_scene_and_writes_stats() {
    let dir = std::env::temp_dir().join(format!("lancer-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let exe = env!("CARGO_BIN_EXE_lancer");
    // No arguments: the built-in scene to ./lancer.png (here at a small size to stay fast).
    let out = std::process::Command::new(exe)
        .current_dir(&dir)
        .args([
            "--width",
            "40",
            "--height",
            "30",
            "--spp",
            "2",
            "--stats-json",
            "stats.json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("wrote lancer.png"));
    let png = std::fs::read(dir.join("lancer.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("stats.json")).unwrap()).unwrap();
    assert_eq!(stats["width"], 40);
    assert_eq!(stats["height"], 30);
    assert_eq!(stats["spp"], 2);
    assert_eq!(stats["rays"]["camera"], 40 * 30 * 2);
    let r = &stats["rays"];
    assert_eq!(
        r["total"].as_u64().unwrap(),
        r["camera"].as_u64().unwrap() + r["shadow"].as_u64().unwrap() + r["secondary"].as_u64().unwrap()
    );
    assert!(r["shadow"].as_u64().unwrap() > 0 && r["secondary"].as_u64().unwrap() > 0);
    // EXR output, and `info`.
    let out = std::process::Command::new(exe)
        .current_dir(&dir)
        .args([
            "render", "-o", "out.exr", "--width", "8", "--height", "8", "--spp", "1", "--quiet",
        ])
        .output()
        .unwrap();
    assert!(out.status.success() && out.stdout.is_empty() && out.stderr.is_empty());
    let exr = std::fs::read(dir.join("out.exr")).unwrap();
    assert_eq!(&exr[..4], &[0x76, 0x2f, 0x31, 0x01], "OpenEXR magic number");
    let out = std::process::Command::new(exe).arg("info").output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("lights: 2") && text.contains("bounds:"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn aov_channels_are_written_into_the_exr() {
    let dir = std::env::temp_dir().join(format!("lancer-aov-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lancer"))
        .current_dir(&dir)
        .args([
            "-o",
            "aov.exr",
            "--aov",
            "albedo,normal,depth",
            "--width",
            "16",
            "--height",
            "16",
            "--spp",
            "2",
            "-q",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let image = exr::prelude::read_first_flat_layer_from_file(dir.join("aov.exr")).unwrap();
    let channels = &image.layer_data.channel_data.list;
    let names: Vec<String> = channels.iter().map(|c| c.name.to_string()).collect();
    for n in [
        "R", "G", "B", "albedo.R", "albedo.G", "albedo.B", "normal.X", "normal.Y", "normal.Z", "depth.Z",
    ] {
        assert!(names.iter().any(|m| m == n), "{n} missing in {names:?}");
    }
    let values = |name: &str| -> Vec<f32> {
        let c = channels.iter().find(|c| c.name.to_string() == name).unwrap();
        c.sample_data.values_as_f32().collect()
    };
    // The camera at z = 3.9 sees the box's back wall (z = −1) in the middle: depth ≈ 4.9 there,
    // its normal is +z, and every normal is unit length.
    let (nx, ny, nz, depth) = (
        values("normal.X"),
        values("normal.Y"),
        values("normal.Z"),
        values("depth.Z"),
    );
    let centre = 8 * 16 + 8;
    assert!((depth[centre] - 4.9).abs() < 0.1, "depth {}", depth[centre]);
    assert!(nz[centre] > 0.99);
    for i in 0..nx.len() {
        let len = (nx[i] * nx[i] + ny[i] * ny[i] + nz[i] * nz[i]).sqrt();
        assert!(len < 1.01, "pixel {i}: |n| = {len}");
    }
    // AOVs need an EXR.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lancer"))
        .current_dir(&dir)
        .args(["-o", "x.png", "--aov", "albedo"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    std::fs::remove_dir_all(&dir).ok();
}
