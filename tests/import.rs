//! Mitsuba XML and pbrt scenes: they render the same image as the lancer scene they mean
//! (written by hand beside them), `lancer convert` then `render` gives the same bytes as
//! rendering the original, broken files give located errors, includes cannot loop, and what
//! cannot be mapped exactly is reported (and refused with --strict).

use lancer::scene::import::{import_file, load_any, ImportOptions};
use lancer::scene::{LoadOptions, Scene};
use std::path::{Path, PathBuf};
use std::process::Command;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/import")
        .join(name)
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lancer-import-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn load(path: &Path) -> Scene {
    load_any(path, &LoadOptions::default(), &ImportOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// The pixels of a render of `scene` (fixed seed).
fn render(scene: &Scene) -> Vec<f32> {
    let opts = lancer::render::RenderOptions::new(scene.film.spp, 2, 7);
    let out = lancer::render::render(scene, &opts, &std::sync::atomic::AtomicBool::new(false), &|_| {}).unwrap();
    out.film.pixels().iter().flat_map(|p| p.to_array()).collect()
}

fn error_of(path: &Path) -> String {
    match load_any(path, &LoadOptions::default(), &ImportOptions::default()) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn mitsuba_scene_renders_exactly_as_the_lancer_scene_it_means() {
    let a = render(&load(&data("box.xml")));
    let b = render(&load(&data("box.toml")));
    assert_eq!(a, b, "box.xml and box.toml differ");
    assert!(a.iter().any(|&v| v > 0.0));
}

#[test]
fn pbrt_scene_renders_exactly_as_the_lancer_scene_it_means() {
    let a = render(&load(&data("box.pbrt")));
    let b = render(&load(&data("boxp.toml")));
    assert_eq!(a, b, "box.pbrt and boxp.toml differ");
}

#[test]
fn convert_then_render_equals_rendering_the_original() {
    let dir = temp_dir("convert");
    for (src, out) in [("box.xml", "m.toml"), ("box.pbrt", "p.toml")] {
        let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
            .arg("convert")
            .arg(data(src))
            .arg("-o")
            .arg(dir.join(out))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let converted = load(&dir.join(out));
        assert_eq!(render(&converted), render(&load(&data(src))), "{src}");
    }
    // pbrt's inline trianglemesh was written beside the output as PLY.
    assert!(dir.join("p_mesh_1.ply").is_file());
    let text = std::fs::read_to_string(dir.join("p.toml")).unwrap();
    assert!(text.contains("file = \"p_mesh_1.ply\""), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn converted_file_names_follow_the_output_folder() {
    let dir = temp_dir("paths");
    std::fs::create_dir_all(dir.join("scene/meshes")).unwrap();
    std::fs::copy(data("floor.ply"), dir.join("scene/meshes/floor.ply")).unwrap();
    std::fs::write(
        dir.join("scene/s.xml"),
        r#"<scene version="3.0.0"><sensor type="perspective"><float name="fov" value="40"/>
           <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
           <shape type="ply"><string name="filename" value="meshes/floor.ply"/></shape></scene>"#,
    )
    .unwrap();
    std::fs::create_dir_all(dir.join("out")).unwrap();
    let opts = ImportOptions {
        strict: false,
        base: Some(dir.join("out")),
    };
    let imp = import_file(&dir.join("scene/s.xml"), &opts).unwrap();
    assert!(
        imp.toml.contains("file = \"../scene/meshes/floor.ply\""),
        "{}",
        imp.toml
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Writes `text` as `name` in a fresh folder and returns the load error.
fn broken(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    error_of(&p)
}

#[test]
fn broken_files_give_located_errors() {
    let dir = temp_dir("broken");
    let sensor = r#"<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>"#;
    let cases: Vec<(&str, String, &str, &str)> = vec![
        ("a.xml", "<scene version=\"3.0.0\">\n<shape type=\"sphere\">\n".into(), "a.xml:", "invalid XML"),
        ("b.xml", "<scene>\n</scene>".into(), "b.xml:1:1", "no `version`"),
        ("c.xml", format!("<scene version=\"3.0.0\">{sensor}\n<shape type=\"sphere\"><float name=\"radius\" value=\"abc\"/></shape></scene>"), "c.xml:2:", "finite number"),
        ("d.xml", format!("<scene version=\"3.0.0\">{sensor}\n<shape type=\"sphere\"><ref id=\"nope\"/></shape></scene>"), "d.xml:2:", "names no element"),
        ("e.xml", format!("<scene version=\"3.0.0\">{sensor}\n<shape type=\"obj\"><string name=\"filename\" value=\"none.obj\"/></shape></scene>"), "e.xml:2:", "cannot load the mesh"),
        ("f.xml", format!("<scene version=\"3.0.0\">{sensor}\n<shape type=\"sphere\"><float name=\"radius\" value=\"-1\"/></shape></scene>"), "f.xml:2:", "radius"),
        ("g.xml", "<scene version=\"3.0.0\"><sensor type=\"perspective\"><float name=\"fov\" value=\"$fov\"/></sensor></scene>".into(), "g.xml:1:", "$fov"),
        ("h.xml", "<!DOCTYPE x [<!ENTITY a \"b\">]><scene version=\"3.0.0\"/>".into(), "h.xml:1:", "DTD"),
        ("i.xml", "<scene version=\"3.0.0\"/>".into(), "i.xml:1:1", "no <sensor>"),
        ("a.pbrt", "Camera \"perspective\"\nWorldBegin\nShape \"sphere\" \"float radius\" [ 1\n".into(), "a.pbrt:3:", "not closed"),
        ("b.pbrt", "Camera \"perspective\"\nWorldBegin\nFrobnicate 1 2\n".into(), "b.pbrt:3:1", "unknown directive"),
        ("c.pbrt", "Camera \"perspective\"\nWorldBegin\nAttributeBegin\n".into(), "c.pbrt:3:1", "without a matching"),
        ("d.pbrt", "Camera \"perspective\"\nWorldBegin\nNamedMaterial \"x\"\n".into(), "d.pbrt:3:", "no material named"),
        ("e.pbrt", "Camera \"perspective\"\nWorldBegin\nShape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"integer indices\" [0 1 7]\n".into(), "e.pbrt:3:1", "out of range"),
        ("f.pbrt", "LookAt 0 0 1 0 0 1 0 1 0\nCamera \"perspective\"\n".into(), "f.pbrt:1:1", "distinct"),
        ("g.pbrt", "Camera \"perspective\"\nWorldBegin\nShape \"sphere\" \"float radius\" -2\n".into(), "g.pbrt:3:1", "radius"),
        ("h.pbrt", "Camera \"perspective\" \"float fov\" 200\n".into(), "h.pbrt:1:1", "fov"),
        ("i.pbrt", "WorldBegin\n".into(), "i.pbrt:1:1", "no Camera"),
        ("j.pbrt", "Camera \"perspective\"\nWorldBegin\nShape \"sphere\" \"float radius\" \"big\"\n".into(), "j.pbrt:3:", "needs numbers"),
        ("x.pbrt", "<scene version=\"3.0.0\"/>".into(), "x.pbrt:1:1", "looks like Mitsuba XML"),
    ];
    for (name, text, at, what) in &cases {
        let e = broken(&dir, name, text);
        assert!(
            e.contains(at) && e.contains(what),
            "{name}: expected `{at}` and `{what}` in:\n{e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn includes_work_and_cannot_loop() {
    let dir = temp_dir("include");
    let cam = "LookAt 0 0 3  0 0 0  0 1 0\nCamera \"perspective\"\nFilm \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\n";
    std::fs::write(dir.join("geo.pbrt"), "Shape \"sphere\"\n").unwrap();
    std::fs::write(dir.join("ok.pbrt"), format!("{cam}WorldBegin\nInclude \"geo.pbrt\"\n")).unwrap();
    assert_eq!(load(&dir.join("ok.pbrt")).shapes.len(), 1);
    std::fs::write(
        dir.join("loop.pbrt"),
        format!("{cam}WorldBegin\nInclude \"loop2.pbrt\"\n"),
    )
    .unwrap();
    std::fs::write(dir.join("loop2.pbrt"), "Import \"loop.pbrt\"\n").unwrap();
    let e = error_of(&dir.join("loop.pbrt"));
    assert!(e.contains("loop2.pbrt:1:8") && e.contains("cycle"), "{e}");
    // A chain of 40 distinct files is refused at the depth limit.
    for i in 0..40 {
        std::fs::write(dir.join(format!("d{i}.pbrt")), format!("Include \"d{}.pbrt\"\n", i + 1)).unwrap();
    }
    std::fs::write(dir.join("deep.pbrt"), format!("{cam}WorldBegin\nInclude \"d0.pbrt\"\n")).unwrap();
    assert!(error_of(&dir.join("deep.pbrt")).contains("nest deeper than"));
    // Mitsuba.
    let sensor = r#"<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>"#;
    std::fs::write(
        dir.join("geo.xml"),
        "<scene version=\"3.0.0\"><shape type=\"sphere\"/></scene>",
    )
    .unwrap();
    std::fs::write(
        dir.join("ok.xml"),
        format!("<scene version=\"3.0.0\">{sensor}<include filename=\"geo.xml\"/></scene>"),
    )
    .unwrap();
    assert_eq!(load(&dir.join("ok.xml")).shapes.len(), 1);
    std::fs::write(
        dir.join("loop.xml"),
        format!("<scene version=\"3.0.0\">{sensor}<include filename=\"loop.xml\"/></scene>"),
    )
    .unwrap();
    assert!(error_of(&dir.join("loop.xml")).contains("cycle"));
    std::fs::write(
        dir.join("dev.xml"),
        format!("<scene version=\"3.0.0\">{sensor}<include filename=\"/dev/zero\"/></scene>"),
    )
    .unwrap();
    assert!(error_of(&dir.join("dev.xml")).contains("cannot include"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn what_cannot_be_mapped_is_noted_and_refused_with_strict() {
    let dir = temp_dir("notes");
    let p = dir.join("s.xml");
    std::fs::write(
        &p,
        r#"<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="30"/>
  <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
<shape type="sphere">
  <bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.3"/></bsdf>
  <float name="frobnication" value="3"/>
</shape>
<medium type="homogeneous"/>
</scene>"#,
    )
    .unwrap();
    let imp = import_file(&p, &ImportOptions::default()).unwrap();
    let notes: Vec<String> = imp.notes.iter().map(|n| imp.note_line(n)).collect();
    let all = notes.join("\n");
    assert!(all.contains("s.xml:5:3") && all.contains("anisotropic"), "{all}");
    assert!(all.contains("s.xml:6:3") && all.contains("`frobnication`"), "{all}");
    assert!(all.contains("s.xml:8:1") && all.contains("media"), "{all}");
    // `lancer info` lists them; --strict refuses the first.
    let info = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .arg("info")
        .arg(&p)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&info.stdout);
    assert!(
        info.status.success() && out.contains("approximated or ignored by the import (3)"),
        "{out}"
    );
    let strict = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["info", "--strict"])
        .arg(&p)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&strict.stderr);
    assert!(
        !strict.status.success() && err.contains("s.xml:5:3") && err.contains("--strict"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mitsuba_serialized_meshes_and_instances_load() {
    let dir = temp_dir("serialized");
    let quad = lancer::mesh::TriangleMesh {
        positions: vec![[-1., -1., 0.], [1., -1., 0.], [1., 1., 0.], [-1., 1., 0.]],
        normals: vec![[0., 0., 1.]; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    };
    let tri = lancer::mesh::TriangleMesh {
        positions: vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    };
    std::fs::write(
        dir.join("m.serialized"),
        lancer::mesh::serialized::write(&[&quad, &tri]),
    )
    .unwrap();
    std::fs::write(
        dir.join("s.xml"),
        r#"<scene version="3.0.0">
<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
<shape type="serialized"><string name="filename" value="m.serialized"/><integer name="shape_index" value="1"/></shape>
<shape type="shapegroup" id="g"><shape type="serialized"><string name="filename" value="m.serialized"/></shape></shape>
<shape type="instance"><ref id="g"/><transform name="to_world"><translate z="-2"/></transform></shape>
<shape type="instance"><ref id="g"/><transform name="to_world"><translate z="-4"/></transform></shape>
</scene>"#,
    )
    .unwrap();
    let scene = load(&dir.join("s.xml"));
    assert_eq!(scene.shapes.len(), 3);
    let tris: Vec<usize> = scene.meshes.iter().map(|m| m.triangles).collect();
    assert!(tris.contains(&1) && tris.contains(&2), "{tris:?}");
    std::fs::write(
        dir.join("bad.xml"),
        std::fs::read_to_string(dir.join("s.xml"))
            .unwrap()
            .replace("value=\"1\"", "value=\"5\""),
    )
    .unwrap();
    assert!(error_of(&dir.join("bad.xml")).contains("holds 2 meshes"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pbrt_instances_lights_and_materials_map() {
    let dir = temp_dir("pbrt-map");
    std::fs::write(
        dir.join("s.pbrt"),
        r#"LookAt 0 0 5  0 0 0  0 1 0
Camera "perspective" "float fov" 45 "float lensradius" 0.1 "float focaldistance" 5
Film "rgb" "integer xresolution" 16 "integer yresolution" 8
Sampler "halton" "integer pixelsamples" 4
Integrator "bdpt" "integer maxdepth" 6
WorldBegin
LightSource "spot" "point3 from" [0 2 0] "point3 to" [0 0 0] "float coneangle" 40 "float conedelta" 10 "blackbody I" 3000
LightSource "distant" "point3 from" [0 1 0] "point3 to" [0 0 0] "rgb L" [1 1 1] "float scale" 2
LightSource "infinite" "rgb L" [0.1 0.1 0.1]
Texture "checks" "spectrum" "checkerboard" "float uscale" 4 "float vscale" 4 "rgb tex1" [1 0 0] "rgb tex2" [0 0 1]
MakeNamedMaterial "a" "string type" "diffuse" "texture reflectance" "checks"
MakeNamedMaterial "b" "string type" "dielectric" "spectrum eta" "glass-BK7"
MakeNamedMaterial "c" "string type" "mix" "string materials" ["a" "b"] "float amount" 0.25
ObjectBegin "tri"
NamedMaterial "c"
Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0] "normal N" [0 0 1 0 0 1 0 0 1]
ObjectEnd
ObjectInstance "tri"
Translate 2 0 0
ObjectInstance "tri"
Material "coateddiffuse" "rgb reflectance" [0.5 0.2 0.1] "float roughness" 0.01
Shape "cylinder" "float radius" 0.5 "float zmin" 0 "float zmax" 1
"#,
    )
    .unwrap();
    let imp = import_file(&dir.join("s.pbrt"), &ImportOptions::default()).unwrap();
    let t = &imp.toml;
    for want in [
        "type = \"thin_lens\"",
        "aperture_radius = 0.1",
        "type = \"bdpt\"",
        "max_depth = 6",
        "cutoff_angle = 40.0",
        "falloff_start = 30.0",
        "{ type = \"blackbody\", temperature = 3000.0 }",
        "irradiance = [2.0, 2.0, 2.0]",
        "direction = [0.0, -1.0, 0.0]",
        "scale = 4.0",
        "ior = \"BK7\"",
        "weight = 0.25",
        "alpha = 0.1",
        "type = \"cylinder\"",
    ] {
        assert!(t.contains(want), "missing `{want}` in\n{t}");
    }
    // Both instances share one mesh.
    let scene = load(&dir.join("s.pbrt"));
    assert_eq!(scene.meshes.len(), 1);
    assert_eq!(scene.meshes[0].instances, 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn random_corruptions_of_both_formats_never_panic() {
    let dir = temp_dir("corrupt");
    let mut rng = 0x9e3779b97f4a7c15u64;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    for (name, src) in [("c.xml", data("box.xml")), ("c.pbrt", data("box.pbrt"))] {
        let text = std::fs::read(&src).unwrap();
        let p = dir.join(name);
        for _ in 0..300 {
            let mut t = text.clone();
            for _ in 0..1 + next() % 4 {
                let i = (next() % t.len() as u64) as usize;
                match next() % 3 {
                    0 => t[i] = (next() % 128) as u8,
                    1 => {
                        t.remove(i);
                    }
                    _ => t.truncate(i.max(1)),
                }
            }
            std::fs::write(&p, &t).unwrap();
            let _ = load_any(&p, &LoadOptions::default(), &ImportOptions::default());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Writes a `w` × `h` EXR, black but for texel `at`.
fn one_texel_exr(path: &Path, w: u32, h: u32, at: (u32, u32)) {
    let mut film = lancer::film::Film::new(w, h);
    film.add_sample(at.0, at.1, lancer::spectrum::Spectrum::splat(100.0), 1.0);
    lancer::film::write_exr(&film, path).unwrap();
}

/// The brightest pixel of a 16 × 16 render.
fn brightest(scene: &Scene) -> (usize, usize) {
    let px = render(scene);
    let i = (0..256).max_by(|&a, &b| px[3 * a].total_cmp(&px[3 * b])).unwrap();
    (i % 16, i / 16)
}

#[test]
fn pbrt_environment_maps_keep_pbrts_orientation() {
    let dir = temp_dir("pbrt-envmap");
    // A camera at the origin, fov 90 over 16 × 16 pixels, sees direction (x, y, z) in its
    // space (pbrt's: +x to the image's right, +y up) at raster (8(1 + x/z), 8(1 − y/z)).
    let camera = |look: &str| {
        format!(
            "LookAt 0 0 0  {look}\nCamera \"perspective\" \"float fov\" 90\n\
             Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n\
             Sampler \"halton\" \"integer pixelsamples\" 16\nIntegrator \"path\"\nWorldBegin\n"
        )
    };
    // pbrt-v4: an 8 × 8 equal-area map lit at texel (5, 4). pbrt's EqualAreaSquareToSphere at
    // its centre (u′, v′ = 3/8, 1/8: r = 1/2, φ = π/8) is ((cos φ, sin φ)·r√(2 − r²), 1 − r²) =
    // (0.611, 0.253, 0.75), here in world space (the CTM is the identity). Looking down +z with
    // +y up, the camera's +x is the world's: raster (14.5, 5.3).
    one_texel_exr(&dir.join("sky.exr"), 8, 8, (5, 4));
    let v4 = format!(
        "{}LightSource \"infinite\" \"string filename\" \"sky.exr\"\n",
        camera("0 0 1  0 1 0")
    );
    std::fs::write(dir.join("v4.pbrt"), v4).unwrap();
    let imp = import_file(&dir.join("v4.pbrt"), &ImportOptions::default()).unwrap();
    assert!(imp.toml.contains("mapping = \"equal_area\""), "{}", imp.toml);
    assert!(
        imp.notes.is_empty(),
        "{:?}",
        imp.notes.iter().map(|n| imp.note_line(n)).collect::<Vec<_>>()
    );
    let (x, y) = brightest(&load(&dir.join("v4.pbrt")));
    assert!(
        x.abs_diff(14) <= 1 && y.abs_diff(5) <= 1,
        "brightest pixel ({x}, {y}), expected (14, 5)"
    );
    // pbrt-v3: a 16 × 8 latitude-longitude map ("mapname", +z up) lit at texel (0, 3):
    // φ = 2π·0.5/16, θ = π·3.5/8, (sin θ cos φ, sin θ sin φ, cos θ) = (0.962, 0.191, 0.195).
    // Looking down +x with +z up, the camera's +x is the world's +y: raster (9.6, 6.4).
    one_texel_exr(&dir.join("latlong.exr"), 16, 8, (0, 3));
    let v3 = format!(
        "{}LightSource \"infinite\" \"string mapname\" \"latlong.exr\" \"rgb L\" [2 2 2]\n",
        camera("1 0 0  0 0 1")
    );
    std::fs::write(dir.join("v3.pbrt"), v3).unwrap();
    let imp = import_file(&dir.join("v3.pbrt"), &ImportOptions::default()).unwrap();
    assert!(
        !imp.toml.contains("mapping") && imp.toml.contains("scale = 2.0"),
        "{}",
        imp.toml
    );
    assert!(
        imp.notes.is_empty(),
        "{:?}",
        imp.notes.iter().map(|n| imp.note_line(n)).collect::<Vec<_>>()
    );
    let (x, y) = brightest(&load(&dir.join("v3.pbrt")));
    assert!(
        x.abs_diff(9) <= 1 && y.abs_diff(6) <= 1,
        "brightest pixel ({x}, {y}), expected (9, 6)"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tabulated_conductor_spectra_are_kept_spectral() {
    // pbrt: eta from a .spd file, k inline; Mitsuba: eta from the same file, k as pairs. Both
    // become lancer tables (no note), which load and render in RGB and spectral modes.
    let dir = temp_dir("spd");
    std::fs::copy(data("gold-eta.spd"), dir.join("gold-eta.spd")).unwrap();
    let pbrt = "LookAt 0 0 4  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n\
        Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\n\
        Sampler \"halton\" \"integer pixelsamples\" 4\nIntegrator \"path\"\nWorldBegin\n\
        LightSource \"infinite\" \"rgb L\" [1 1 1]\n\
        Material \"conductor\" \"spectrum eta\" \"gold-eta.spd\" \"spectrum k\" [400 1.95 500 1.84 600 3.0 700 3.9]\n\
        Shape \"sphere\" \"float radius\" 1\n";
    std::fs::write(dir.join("s.pbrt"), pbrt).unwrap();
    let xml = r#"<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="40"/>
  <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
  <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
<emitter type="constant"><rgb name="radiance" value="1"/></emitter>
<shape type="sphere">
  <bsdf type="conductor">
    <spectrum name="eta" filename="gold-eta.spd"/>
    <spectrum name="k" value="400:1.95, 500:1.84, 600:3.0, 700:3.9"/>
  </bsdf>
</shape>
</scene>"#;
    std::fs::write(dir.join("s.xml"), xml).unwrap();
    for name in ["s.pbrt", "s.xml"] {
        let p = dir.join(name);
        let imp = import_file(&p, &ImportOptions::default()).unwrap();
        assert!(
            imp.toml
                .contains("eta = { wavelengths = [400.0, 500.0, 600.0, 700.0], values = [1.47, 0.97, 0.25, 0.13] }")
                && imp
                    .toml
                    .contains("k = { wavelengths = [400.0, 500.0, 600.0, 700.0], values = [1.95, 1.84, 3.0, 3.9] }"),
            "{name}:\n{}",
            imp.toml
        );
        let notes: Vec<String> = imp.notes.iter().map(|n| imp.note_line(n)).collect();
        assert!(!notes.iter().any(|n| n.contains("spectr")), "{name}: {notes:?}");
        // The converted TOML loads; both modes render a gold sphere (red > blue).
        let toml = dir.join(format!("{name}.toml"));
        std::fs::write(&toml, &imp.toml).unwrap();
        for spectral in [false, true] {
            let text = imp
                .toml
                .replacen("[film]", &format!("[film]\nspectral = {spectral}"), 1);
            std::fs::write(&toml, &text).unwrap();
            let px = render(&load(&toml));
            let (r, b): (f32, f32) = (px.iter().step_by(3).sum(), px.iter().skip(2).step_by(3).sum());
            assert!(
                px.iter().all(|c| c.is_finite()) && r > 1.2 * b && b > 0.0,
                "{name} spectral {spectral}: {r} {b}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The notes of importing `path`, one line each, and the TOML.
fn convert(path: &Path) -> (String, String) {
    let imp = import_file(path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let notes: Vec<String> = imp.notes.iter().map(|n| imp.note_line(n)).collect();
    (imp.toml, notes.join("\n"))
}

/// Constructs that real pbrt-v4 scenes use (found by converting mmp/pbrt-v4-scenes): named
/// materials used before they are made (contemporary-bathroom), pbrt's other named metal
/// spectra (bistro's metal-CuZn), conductors given by reflectance and imagemaps with scale and
/// invert (kroken), equal-area skies absent at convert time, emitters of alpha 0, non-uv
/// texture mappings.
#[test]
fn pbrt_constructs_of_real_scenes() {
    let dir = temp_dir("pbrt-real");
    let head = "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n\
        Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n\
        Sampler \"independent\" \"integer pixelsamples\" 4\nIntegrator \"path\"\nWorldBegin\n\
        LightSource \"infinite\" \"rgb L\" [1 1 1]\n";
    let make = "MakeNamedMaterial \"red\" \"string type\" \"diffuse\" \"rgb reflectance\" [0.8 0.1 0.1]\n";
    let shape = "AttributeBegin\nNamedMaterial \"red\"\nShape \"sphere\" \"float radius\" 1\nAttributeEnd\n";
    // A material named before it is made renders as one made first.
    std::fs::write(dir.join("late.pbrt"), format!("{head}{shape}{make}")).unwrap();
    std::fs::write(dir.join("early.pbrt"), format!("{head}{make}{shape}")).unwrap();
    let late = render(&load(&dir.join("late.pbrt")));
    assert_eq!(late, render(&load(&dir.join("early.pbrt"))));
    let centre = &late[3 * (8 * 16 + 8)..3 * (8 * 16 + 8) + 3];
    assert!(centre[0] > 2.0 * centre[2], "a red sphere: {centre:?}");
    std::fs::write(dir.join("never.pbrt"), format!("{head}{shape}")).unwrap();
    let e = error_of(&dir.join("never.pbrt"));
    assert!(
        e.contains("never.pbrt:9:15") && e.contains("no MakeNamedMaterial defines it"),
        "{e}"
    );

    let p = dir.join("misc.pbrt");
    std::fs::write(
        &p,
        format!(
            "{head}LightSource \"infinite\" \"string filename\" \"sky.exr\"\n\
             Material \"conductor\" \"spectrum eta\" \"metal-CuZn-eta\" \"spectrum k\" \"metal-CuZn-k\"\n\
             Shape \"sphere\" \"float radius\" 0.5\n\
             Material \"conductor\" \"rgb reflectance\" [0.5 0.2 0]\n\
             Shape \"sphere\" \"float radius\" 0.4\n\
             Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"t.png\" \"float scale\" 2 \"bool invert\" true\n\
             Texture \"s\" \"spectrum\" \"checkerboard\" \"string mapping\" \"spherical\"\n\
             Material \"diffuse\" \"texture reflectance\" \"t\"\n\
             Shape \"sphere\" \"float radius\" 0.3\n\
             Texture \"r\" \"float\" \"imagemap\" \"string filename\" \"r.png\"\n\
             Material \"conductor\" \"texture roughness\" \"r\" \"spectrum eta\" \"metal-Ag-eta\" \"spectrum k\" \"metal-Ag-k\"\n\
             Shape \"sphere\" \"float radius\" 0.2\n\
             AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [5 5 5]\n\
             Shape \"sphere\" \"float radius\" 90 \"float alpha\" 0\nAttributeEnd\n"
        ),
    )
    .unwrap();
    let (toml, notes) = convert(&p);
    for want in [
        "cannot read sky.exr to check its shape",
        "no data for pbrt's named spectrum \"metal-CuZn-eta\"",
        "the \"spherical\" texture mapping is not supported",
        "an emitter with alpha 0 is neither seen nor emits",
        "a float image as a roughness is read by its colour",
    ] {
        assert!(notes.contains(want), "no `{want}` in\n{notes}");
    }
    for want in [
        "mapping = \"equal_area\"",
        "preset = \"Cu\"",
        // r = 0.5: k = 2·√0.5/√0.5 = 2; r = 0.2: 2·√0.2/√0.8 = 1.
        "eta = [1.0, 1.0, 1.0]\nk = [2.0, 1.0, 0.0]",
        "{ type = \"mix\", color0 = 1.0, color1 = 0.0, amount = { type = \"scale\", texture = { type = \"bitmap\", file = \"t.png\" }, scale = 2.0 } }",
        // A float texture as roughness: lancer's α map, remapped as pbrt does.
        "preset = \"Ag\"\nalpha = { type = \"bitmap\", file = \"r.png\" }\nremap_roughness = true",
    ] {
        assert!(toml.contains(want), "no `{want}` in\n{toml}");
    }
    assert!(!toml.contains("radius = 90"), "{toml}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Constructs that real Mitsuba scenes use (mitsuba-data, the tutorials): `<path>` folders
/// where meshes are looked for, `direct_projective`, a pinhole's `focus_distance`, tabulated
/// reflectance spectra, a textured roughness.
#[test]
fn mitsuba_constructs_of_real_scenes() {
    let dir = temp_dir("mitsuba-real");
    std::fs::create_dir_all(dir.join("common/meshes")).unwrap();
    let quad = lancer::mesh::TriangleMesh {
        positions: vec![[-1., -1., 0.], [1., -1., 0.], [1., 1., 0.], [-1., 1., 0.]],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    };
    std::fs::write(
        dir.join("common/meshes/quad.serialized"),
        lancer::mesh::serialized::write(&[&quad]),
    )
    .unwrap();
    lancer::mesh::write_ply(&quad, &dir.join("common/meshes/quad.ply")).unwrap();
    let p = dir.join("s.xml");
    std::fs::write(
        &p,
        r#"<scene version="3.0.0">
<path value="common"/>
<integrator type="direct_projective"/>
<sensor type="perspective"><float name="fov" value="40"/><float name="focus_distance" value="3"/>
  <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
  <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
<emitter type="constant"/>
<shape type="serialized"><string name="filename" value="meshes/quad.serialized"/>
  <bsdf type="diffuse"><spectrum name="reflectance" value="400:0.1, 500:0.1, 600:0.8, 700:0.8"/></bsdf></shape>
<shape type="sphere"><float name="radius" value="0.1"/><point name="center" x="0" y="0" z="-3"/>
  <bsdf type="roughconductor"><texture type="checkerboard" name="alpha"/></bsdf></shape>
<shape type="ply"><string name="filename" value="meshes/quad.ply"/>
  <transform name="to_world"><translate z="-1"/></transform></shape>
</scene>"#,
    )
    .unwrap();
    let (toml, notes) = convert(&p);
    assert!(
        notes.contains("\"direct_projective\" is rendered by lancer's direct integrator")
            && notes.contains("rendered as its sRGB colour")
            && !notes.contains("focus_distance")
            && !notes.contains("<path>"),
        "{notes}"
    );
    assert!(
        toml.contains("type = \"direct\"")
            && toml.contains("file = \"common/meshes/quad.ply\"")
            && toml.contains(
                "alpha = { type = \"checkerboard\", color0 = [0.4, 0.4, 0.4], color1 = [0.2, 0.2, 0.2], scale = 2.0 }"
            ),
        "{toml}"
    );
    let px = render(&load(&p));
    let centre = &px[3 * (4 * 8 + 4)..3 * (4 * 8 + 4) + 3];
    assert!(
        centre[0] > 2.0 * centre[2] && centre[2] > 0.0,
        "a reddish quad: {centre:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
