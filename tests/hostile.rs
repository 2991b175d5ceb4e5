//! Hostile scenes through the command line: files a scene names must be regular files, so
//! that a device, a FIFO or a folder gives an error at once (never a hang or an endless
//! read), and no file appears outside the output folder.

use std::path::{Path, PathBuf};
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lancer-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The files under `dir`, sorted.
fn listing(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

/// Renders `scene` (written to `dir/scene.toml`) into `dir/out/x.png` with a 20 s watchdog;
/// returns stderr. The render must fail, leaving `dir` as it was but for the scene file and
/// the empty output folder.
fn refused(dir: &Path, scene: &str) -> String {
    refused_with(dir, scene, &[])
}

/// [`refused`] with more command-line arguments (`--limit`, `--max-memory`).
fn refused_with(dir: &Path, scene: &str, extra: &[&str]) -> String {
    refused_as(dir, "scene.toml", scene, extra)
}

/// [`refused_with`] for a scene file named `name` (`.xml`, `.pbrt` scenes).
fn refused_as(dir: &Path, name: &str, scene: &str, extra: &[&str]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, scene).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let before = listing(dir);
    let mut child = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["render", "-q", "--spp", "1", "--width", "8", "--height", "8"])
        .arg(&path)
        .arg("-o")
        .arg(out.join("x.png"))
        .args(extra)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t.elapsed().as_secs() > 20 {
            let _ = child.kill();
            panic!("the render hung on:\n{scene}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert!(!o.status.success(), "accepted:\n{scene}");
    assert_eq!(listing(dir), before, "files appeared");
    assert!(listing(&out).is_empty(), "an output appeared");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const BASE: &str = r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 3.0]
target = [0.0, 0.0, 0.0]
fov = 40.0

[film]
width = 8
height = 8

[materials.m]
type = "diffuse"
reflectance = [0.5, 0.5, 0.5]

[[lights]]
type = "point"
position = [0.0, 2.0, 2.0]
intensity = [10.0, 10.0, 10.0]
"#;

#[test]
fn devices_fifos_and_folders_named_by_a_scene_are_refused() {
    let dir = temp_dir("files");
    // A device as a mesh (through a link with the right extension): an error naming it, not
    // an endless read of zeros.
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.ply")).unwrap();
    let mesh = format!("{BASE}\n[[shapes]]\ntype = \"mesh\"\nfile = \"zero.ply\"\nmaterial = \"m\"\n");
    let e = refused(&dir, &mesh);
    assert!(
        e.contains("zero.ply") && e.contains("a device, not a regular file"),
        "{e}"
    );
    // A folder as a mesh.
    std::fs::create_dir_all(dir.join("folder.obj")).unwrap();
    let e = refused(
        &dir,
        &format!("{BASE}\n[[shapes]]\ntype = \"mesh\"\nfile = \"folder.obj\"\nmaterial = \"m\"\n"),
    );
    assert!(e.contains("folder.obj") && e.contains("a folder"), "{e}");
    // A FIFO as a texture and as a volume: an error, not a read that blocks forever.
    let fifo = dir.join("pipe.png");
    let ok = Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    if ok {
        let tex = format!(
            "{BASE}\n[materials.t]\ntype = \"diffuse\"\nreflectance = {{ type = \"bitmap\", file = \"pipe.png\" }}\n\n[[shapes]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"t\"\n"
        );
        let e = refused(&dir, &tex);
        assert!(e.contains("pipe.png") && e.contains("FIFO"), "{e}");
        let env = format!("{BASE}\n[[lights]]\ntype = \"envmap\"\nfile = \"pipe.png\"\n");
        let e = refused(&dir, &env);
        assert!(e.contains("pipe.png") && e.contains("FIFO"), "{e}");
        std::fs::rename(&fifo, dir.join("pipe.nrrd")).unwrap();
        let vol = format!(
            "{BASE}\n[[shapes]]\ntype = \"implicit\"\nfield = \"volume\"\nfile = \"pipe.nrrd\"\niso = 0.5\nmaterial = \"m\"\n"
        );
        let e = refused(&dir, &vol);
        assert!(e.contains("pipe.nrrd") && e.contains("FIFO"), "{e}");
    }
    // The scene file itself.
    let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["info", "/dev/zero"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("not a regular file"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_scene_cannot_make_lancer_write_outside_the_output_folder() {
    let dir = temp_dir("cache");
    let elsewhere = temp_dir("cache-elsewhere");
    let target = elsewhere.join("planted.radiosity");
    let scene = |cache: &str| {
        format!(
            "{BASE}\n[integrator]\ntype = \"radiosity\"\npatch_size = 0.5\ncache = \"{cache}\"\n\n[[shapes]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"m\"\n"
        )
    };
    let path = dir.join("scene.toml");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let render = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_lancer"))
            .args(["render", "-q", "--spp", "1", "--width", "8", "--height", "8"])
            .arg(&path)
            .args(args)
            .output()
            .unwrap()
    };
    // A cache elsewhere (an absolute path, or a relative one climbing out): read if there,
    // never written; the render itself goes on, with a warning.
    for cache in [target.display().to_string(), "../../planted.radiosity".to_string()] {
        std::fs::write(&path, scene(&cache)).unwrap();
        let o = render(&["-o", out.join("x.png").to_str().unwrap()]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{e}");
        assert!(e.contains("outside the output's folder"), "{e}");
        assert!(!target.exists() && !dir.join("../../planted.radiosity").exists());
        assert_eq!(listing(&elsewhere), Vec::<PathBuf>::new());
    }
    // Inside the output's folder it is written, and read back by the next render.
    std::fs::write(&path, scene("out/solution.radiosity")).unwrap();
    let o = render(&["-o", out.join("x.png").to_str().unwrap()]);
    assert!(o.status.success() && !String::from_utf8_lossy(&o.stderr).contains("outside"));
    assert!(out.join("solution.radiosity").is_file());
    // `lancer radiosity` follows the same rule.
    std::fs::write(&path, scene(&target.display().to_string())).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .arg("radiosity")
        .arg(&path)
        .arg("-o")
        .arg(out.join("lit.glb"))
        .output()
        .unwrap();
    assert!(o.status.success() && out.join("lit.glb").is_file());
    assert!(!target.exists());
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&elsewhere).unwrap();
}

/// Renders `scene` with `extra` arguments into `dir/out/x.png`; it must succeed.
fn accepted(dir: &Path, scene: &str, extra: &[&str]) {
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["render", "-q", "--spp", "1", "--width", "8", "--height", "8"])
        .arg(&path)
        .arg("-o")
        .arg(out.join("x.png"))
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}\n{scene}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_file(out.join("x.png")).unwrap();
}

/// `e` names the limit and the option that raises it.
fn names_limit(e: &str, name: &str) {
    assert!(
        e.contains("more than the limit of") && e.contains(&format!("--limit {name}=N")),
        "{e}"
    );
}

/// A `[[shapes]]` entry for `file` as a mesh.
fn mesh(file: &str) -> String {
    format!("{BASE}\n[[shapes]]\ntype = \"mesh\"\nfile = \"{file}\"\nmaterial = \"m\"\n")
}

/// A binary PLY header declaring `faces` faces over three vertices, and no body.
fn ply_header(faces: u64) -> String {
    format!("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face {faces}\nproperty list uchar int vertex_indices\nend_header\n")
}

fn triangle_shapes(n: usize) -> String {
    let mut s = BASE.to_string();
    for i in 0..n {
        let z = -(i as f32);
        s += &format!("\n[[shapes]]\ntype = \"triangle\"\nvertices = [[0.0, 0.0, {z}], [1.0, 0.0, {z}], [0.0, 1.0, {z}]]\nmaterial = \"m\"\n");
    }
    s
}

#[test]
fn triangle_counts_are_limited_over_the_whole_scene() {
    let dir = temp_dir("triangles");
    // A 200-byte header claiming 3·10⁸ faces: refused from the header, naming the option.
    std::fs::write(dir.join("big.ply"), ply_header(300_000_000)).unwrap();
    let e = refused(&dir, &mesh("big.ply"));
    names_limit(&e, "triangles");
    assert!(e.contains("300,000,000 triangles") && e.contains("big.ply"), "{e}");
    // 4·10⁹ faces pass no option: 32-bit indices are a format limit.
    std::fs::write(dir.join("huge.ply"), ply_header(4_000_000_000)).unwrap();
    let e = refused_with(&dir, &mesh("huge.ply"), &["--limit", "triangles=1e10"]);
    assert!(e.contains("format limit") && e.contains("no option raises it"), "{e}");
    // Raised, the 3·10⁸ faces are next checked against memory and the file's length.
    let e = refused_with(
        &dir,
        &mesh("big.ply"),
        &["--limit", "triangles=1e9", "--max-memory", "1G"],
    );
    assert!(
        e.contains("loading the mesh needs about") && e.contains("--max-memory"),
        "{e}"
    );
    let e = refused_with(
        &dir,
        &mesh("big.ply"),
        &["--limit", "triangles=1e9", "--max-memory", "unlimited"],
    );
    assert!(e.contains("the file ends early"), "{e}");
    // The total over all shapes and files: four triangle shapes and an OBJ of two.
    std::fs::write(dir.join("quad.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
    let scene = triangle_shapes(4) + "\n[[shapes]]\ntype = \"mesh\"\nfile = \"quad.obj\"\nmaterial = \"m\"\n";
    let e = refused_with(&dir, &scene, &["--limit", "triangles=5"]);
    names_limit(&e, "triangles");
    assert!(
        e.contains("the scene has 6 triangles (2 in this file, 4 before)"),
        "{e}"
    );
    let e = refused_with(&dir, &triangle_shapes(4), &["--limit", "triangles=3"]);
    names_limit(&e, "triangles");
    // Just at the limit, the scene loads and renders.
    accepted(&dir, &scene, &["--limit", "triangles=6"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A PNG whose IHDR declares `w` × `h` pixels, with an empty IDAT.
fn png_header(w: u32, h: u32) -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
            }
        }
        !c
    }
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    for chunk in [ihdr, b"IDAT".to_vec(), b"IEND".to_vec()] {
        png.extend_from_slice(&(chunk.len() as u32 - 4).to_be_bytes());
        png.extend_from_slice(&chunk);
        png.extend_from_slice(&crc32(&chunk).to_be_bytes());
    }
    png
}

fn textured(file: &str) -> String {
    format!("{BASE}\n[materials.t]\ntype = \"diffuse\"\nreflectance = {{ type = \"bitmap\", file = \"{file}\" }}\n\n[[shapes]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"t\"\n")
}

#[test]
fn texture_and_environment_pixels_are_limited_from_their_headers() {
    let dir = temp_dir("texels");
    // PNG and HDR headers claiming 4·10⁸ pixels: refused before the pixels are allocated.
    std::fs::write(dir.join("big.png"), png_header(20_000, 20_000)).unwrap();
    let e = refused(&dir, &textured("big.png"));
    names_limit(&e, "texture_pixels");
    assert!(e.contains("20000 × 20000") && e.contains("400,000,000 pixels"), "{e}");
    std::fs::write(
        dir.join("big.hdr"),
        "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 20000 +X 20000\n",
    )
    .unwrap();
    let e = refused(
        &dir,
        &format!("{BASE}\n[[lights]]\ntype = \"envmap\"\nfile = \"big.hdr\"\n"),
    );
    names_limit(&e, "texture_pixels");
    // Past 2^31 pixels no option helps.
    std::fs::write(
        dir.join("huge.hdr"),
        "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n",
    )
    .unwrap();
    let e = refused_with(&dir, &textured("huge.hdr"), &["--limit", "texture_pixels=2^31"]);
    assert!(e.contains("format limit"), "{e}");
    // A real 8 × 8 EXR (rendered here) past a lowered limit; the total counts every image.
    let exr = dir.join("small.exr");
    let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["render", "-q", "--spp", "1", "--width", "8", "--height", "8", "-o"])
        .arg(&exr)
        .output()
        .unwrap();
    assert!(o.status.success());
    let e = refused_with(&dir, &textured("small.exr"), &["--limit", "texture_pixels=63"]);
    names_limit(&e, "texture_pixels");
    let both = textured("small.exr") + "\n[[lights]]\ntype = \"envmap\"\nfile = \"small.exr\"\n";
    accepted(&dir, &both, &["--limit", "texture_pixels=64"]);
    std::fs::copy(&exr, dir.join("other.exr")).unwrap();
    let two = textured("small.exr") + "\n[[lights]]\ntype = \"envmap\"\nfile = \"other.exr\"\n";
    let e = refused_with(&dir, &two, &["--limit", "texture_pixels=100"]);
    assert!(e.contains("128 pixels (64 before this one)"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn volume_samples_are_limited_from_the_nrrd_header() {
    let dir = temp_dir("voxels");
    let header = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1024 1024 1024\nencoding: raw\n\n";
    std::fs::write(dir.join("big.nrrd"), header).unwrap();
    let vol = format!("{BASE}\n[[shapes]]\ntype = \"implicit\"\nfield = \"volume\"\nfile = \"big.nrrd\"\niso = 0.5\nmaterial = \"m\"\n");
    let e = refused(&dir, &vol);
    names_limit(&e, "voxels");
    assert!(e.contains("1,073,741,824 samples") && e.contains("line 4"), "{e}");
    // Raised, the header is then found not to match the file (nothing was allocated).
    let e = refused_with(&dir, &vol, &["--limit", "voxels=2^31", "--max-memory", "unlimited"]);
    assert!(e.contains("bytes after the header"), "{e}");
    let e = refused_with(&dir, &vol, &["--limit", "voxels=2^31", "--max-memory", "1G"]);
    assert!(e.contains("loading the volume needs about 4.0 GiB"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn sphere() -> &'static str {
    "\n[[shapes]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"m\"\n"
}

#[test]
fn film_photon_and_patch_counts_are_limited() {
    let dir = temp_dir("counts");
    // Film: the scene's own size (the command line's --width/--height come after).
    let film = BASE.replace("width = 8\nheight = 8", "width = 16384\nheight = 16384") + sphere();
    let e = refused(&dir, &film);
    names_limit(&e, "film_pixels");
    assert!(e.contains("scene.toml:8:1") && e.contains("268,435,456 pixels"), "{e}");
    // Photons, at the key.
    let photons = format!(
        "{BASE}\n[integrator]\ntype = \"photon\"\nphotons = 20000000\n{}",
        sphere()
    );
    let e = refused(&dir, &photons);
    names_limit(&e, "photons");
    assert!(
        e.contains("photons = 20,000,000") && e.contains("scene.toml:23:11"),
        "{e}"
    );
    let sppm = format!("{BASE}\n[integrator]\ntype = \"sppm\"\nphotons = 2000\n{}", sphere());
    let e = refused_with(&dir, &sppm, &["--limit", "photons=1000"]);
    names_limit(&e, "photons");
    // Radiosity patches: the command line's limit, and the matrix method's own.
    let radiosity = |method: &str| {
        format!(
            "{BASE}\n[integrator]\ntype = \"radiosity\"\nmethod = \"{method}\"\npatch_size = 0.1\n{}",
            sphere()
        )
    };
    let e = refused_with(&dir, &radiosity("hierarchical"), &["--limit", "patches=100"]);
    assert!(
        e.contains("more than the limit of 100") && e.contains("--limit patches=N"),
        "{e}"
    );
    let e = refused_with(&dir, &radiosity("matrix"), &["--limit", "matrix_patches=100"]);
    names_limit(&e, "matrix_patches");
    // Radiosity through `lancer radiosity` takes the same options.
    let path = dir.join("scene.toml");
    std::fs::write(&path, radiosity("hierarchical")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .arg("radiosity")
        .arg(&path)
        .arg("-o")
        .arg(dir.join("out/lit.glb"))
        .args(["--limit", "patches=100"])
        .output()
        .unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--limit patches=N"));
    assert!(!dir.join("out/lit.glb").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn expression_size_nesting_and_csg_depth_are_limited() {
    let dir = temp_dir("expressions");
    let implicit = |function: &str| {
        format!("{BASE}\n[[shapes]]\ntype = \"implicit\"\nfunction = \"{function}\"\nbounds = {{ min = [-1.0, -1.0, -1.0], max = [1.0, 1.0, 1.0] }}\nmaterial = \"m\"\n")
    };
    // 3,000 terms: about 12,000 operations.
    let long = "x*y + ".repeat(3000) + "x*x + y*y + z*z - 1";
    let e = refused(&dir, &implicit(&long));
    names_limit(&e, "expression_ops");
    assert!(e.contains("the expression has 12,0"), "{e}");
    // A sphere's dozen operations, under a lowered and at the default limit.
    let e = refused_with(&dir, &implicit("x*x + y*y + z*z - 1"), &["--limit", "expression_ops=5"]);
    names_limit(&e, "expression_ops");
    accepted(&dir, &implicit("x*x + y*y + z*z - 1"), &[]);
    // 200 levels of parentheses.
    let deep = "(".repeat(200) + "x*x + y*y + z*z - 1" + &")".repeat(200);
    let e = refused(&dir, &implicit(&deep));
    names_limit(&e, "expression_depth");
    accepted(&dir, &implicit(&deep), &["--limit", "expression_depth=500"]);
    let e = refused_with(&dir, &implicit(&deep), &["--limit", "expression_depth=5000"]);
    assert!(e.contains("at most 1,024"), "{e}");
    // A CSG tree 36 unions deep (TOML itself nests at most about 38).
    let mut sdf = "{ type = \"sphere\", radius = 0.5 }".to_string();
    for _ in 0..36 {
        sdf = format!("{{ type = \"union\", children = [{sdf}] }}");
    }
    let csg = format!("{BASE}\n[[shapes]]\ntype = \"implicit\"\nfield = \"sdf\"\nsdf = {sdf}\nbounds = {{ min = [-1.0, -1.0, -1.0], max = [1.0, 1.0, 1.0] }}\nmaterial = \"m\"\n");
    let e = refused(&dir, &csg);
    names_limit(&e, "csg_depth");
    assert!(e.contains("nested 33 levels deep"), "{e}");
    accepted(&dir, &csg, &["--limit", "csg_depth=36"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn max_memory_refuses_a_render_before_it_starts() {
    let dir = temp_dir("memory");
    // A 16384² film (allowed by --limit) needs 51 GiB of films: refused at once.
    let t = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["render", "-q", "--spp", "1", "--width", "16384", "--height", "16384"])
        .args(["--limit", "film_pixels=2^28", "--max-memory", "100M", "-o"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && t.elapsed().as_secs() < 5, "{e}");
    assert!(
        e.contains("needs about 51 GiB")
            && e.contains("--max-memory 100 MiB")
            && e.contains("3 films × 68 B × 16384 × 16384 px"),
        "{e}"
    );
    assert_eq!(listing(&dir), Vec::<PathBuf>::new(), "files appeared");
    // Also from a scene file, with the photon maps among the terms.
    let photons = format!(
        "{BASE}\n[integrator]\ntype = \"photon\"\nphotons = 9000000\n{}",
        sphere()
    );
    let e = refused_with(&dir, &photons, &["--max-memory", "200M"]);
    assert!(
        e.contains("global photon map 9,000,000 paths") && e.contains("--max-memory"),
        "{e}"
    );
    // A normal scene within its memory, and with limits raised, renders.
    accepted(
        &dir,
        &(BASE.to_string() + sphere()),
        &["--max-memory", "1G", "--limit", "film_pixels=1e8"],
    );
    let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["render", "--max-memory", "lots", "-o"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected a memory size such as 8G"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn includes_of_imported_scenes_cannot_loop_or_read_devices() {
    let dir = temp_dir("includes");
    let sensor = r#"<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>"#;
    let e = refused_as(
        &dir,
        "scene.xml",
        &format!("<scene version=\"3.0.0\">{sensor}<include filename=\"scene.xml\"/></scene>"),
        &[],
    );
    assert!(
        e.contains("scene.xml:1:") && e.contains("the include makes a cycle"),
        "{e}"
    );
    let e = refused_as(
        &dir,
        "scene.pbrt",
        "Camera \"perspective\"\nWorldBegin\nInclude \"/dev/zero\"\n",
        &[],
    );
    assert!(
        e.contains("scene.pbrt:3:9") && e.contains("cannot include /dev/zero"),
        "{e}"
    );
    let e = refused_as(
        &dir,
        "fifo.pbrt",
        "Camera \"perspective\"\nWorldBegin\nImport \"fifo.pbrt\"\n",
        &[],
    );
    assert!(e.contains("cycle"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
