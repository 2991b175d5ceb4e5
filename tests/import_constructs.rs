//! One construct at a time: small Mitsuba 3 and pbrt-v4 scenes under
//! `tests/data/import/constructs/` render bit-identically to the lancer TOML scenes written by
//! hand beside them (from lancer's documented format and docs/importing.md's conventions, not
//! from `lancer convert`). Constructs that lancer only approximates are checked for their note.
//! Each function's doc lists the constructs it covers.

use lancer::scene::import::{import_file, load_any, ImportOptions};
use lancer::scene::{LoadOptions, Scene};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/import/constructs")
        .join(name)
}

/// A fresh temporary folder holding copies of `files` from the constructs folder.
fn stage(name: &str, files: &[&str]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lancer-constructs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for f in files {
        std::fs::copy(data(f), d.join(f)).unwrap();
    }
    d
}

fn load(path: &Path) -> Scene {
    load_any(path, &LoadOptions::default(), &ImportOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .0
}

/// The pixels of a render of `scene` (its own spp, two threads, a fixed seed).
fn render(scene: &Scene) -> Vec<f32> {
    let opts = lancer::render::RenderOptions::new(scene.film.spp, 2, 11);
    let out = lancer::render::render(scene, &opts, &std::sync::atomic::AtomicBool::new(false), &|_| {}).unwrap();
    out.film.pixels().iter().flat_map(|p| p.to_array()).collect()
}

/// The import's notes, one line each.
fn notes(path: &Path) -> Vec<String> {
    let imp = import_file(path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    imp.notes.iter().map(|n| imp.note_line(n)).collect()
}

/// `original` (Mitsuba or pbrt) renders the same bytes as `toml`, and the import noted exactly
/// the notes containing `expected` (none for an exact mapping).
fn same(original: &Path, toml: &Path, expected: &[&str]) {
    let n = notes(original);
    for e in expected {
        assert!(
            n.iter().any(|l| l.contains(e)),
            "{}: no note with `{e}` in {n:#?}",
            original.display()
        );
    }
    let unexpected: Vec<&String> = n.iter().filter(|l| !expected.iter().any(|e| l.contains(e))).collect();
    assert!(
        unexpected.is_empty(),
        "{}: unexpected notes {unexpected:#?}",
        original.display()
    );
    let a = render(&load(original));
    let b = render(&load(toml));
    assert!(a.iter().any(|&v| v > 0.0), "{}: a black image", original.display());
    if a != b {
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        panic!(
            "{} and {} differ in {differ} of {} values",
            original.display(),
            toml.display(),
            a.len()
        );
    }
}

/// Mitsuba: `<default>`/`$name`/`${name}`, `<include>`, `id`/`<ref>`, `<lookat>`, `<translate>`,
/// `<rotate>`, `<scale>`, `<matrix>`; a `perspective` sensor (fov_axis x), hdrfilm
/// width/height with a box rfilter, sample_count; `path` (max_depth and rr_depth − 1);
/// rectangle, cube, sphere, disk, cylinder; diffuse, twosided; area and point emitters.
#[test]
fn mitsuba_structure_transforms_and_analytic_shapes() {
    same(&data("m_basic.xml"), &data("m_basic.toml"), &[]);
}

/// Mitsuba: a `thinlens` sensor with fov_axis y, a Gaussian rfilter, no `<sampler>`
/// (independent, 4 spp), `direct`; conductor (preset), roughconductor (ggx, alpha),
/// dielectric (named int_ior), roughdielectric, thindielectric, plastic, roughplastic,
/// blendbsdf (a number and a texture as its weight); spot (noted), directional and constant
/// emitters.
#[test]
fn mitsuba_lens_bsdfs_and_emitters() {
    same(
        &data("m_lens.xml"),
        &data("m_lens.toml"),
        &["Mitsuba's spot falls off linearly in angle"],
    );
    // A textured blend weight (Mitsuba reads it by luminance, as lancer does).
    let dir = stage("m-lens", &["tex.png"]);
    let xml = variant(
        &dir,
        "m_lens.xml",
        &[(
            "<float name=\"weight\" value=\"0.3\"/>",
            "<texture type=\"bitmap\" name=\"weight\"><string name=\"filename\" value=\"tex.png\"/></texture>",
        )],
    );
    let toml = variant(
        &dir,
        "m_lens.toml",
        &[(
            "weight = 0.3",
            "weight = { type = \"bitmap\", file = \"tex.png\", to_uv = [[1.0, 0.0, 0.0], [0.0, -1.0, 1.0]] }",
        )],
    );
    same(&xml, &toml, &["Mitsuba's spot falls off linearly in angle"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A quad folded along its diagonal, without normals (so that smooth shading shows), as
/// `quad.serialized` (Mitsuba's format) and, for the TOML scene, as `quad_serialized.ply`.
fn write_serialized_quad(dir: &Path) {
    let quad = lancer::mesh::TriangleMesh {
        positions: vec![[-1., -1., 0.], [1., -1., 0.], [1., 1., 0.8], [-1., 1., 0.]],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    };
    std::fs::write(dir.join("quad.serialized"), lancer::mesh::serialized::write(&[&quad])).unwrap();
    lancer::mesh::write_ply(&quad, &dir.join("quad_serialized.ply")).unwrap();
}

/// Mitsuba: obj, ply, serialized, face_normals, flip_normals (noted), bitmap and checkerboard
/// (to_uv scale) textures, envmap, fov_axis larger, a tent rfilter, `stratified`, `bdpt`,
/// `ptracer` (noted: rendered by BDPT).
#[test]
fn mitsuba_meshes_textures_and_envmap() {
    let dir = stage(
        "m-mesh",
        &["m_mesh.xml", "m_mesh.toml", "quad.obj", "tri.ply", "tex.png"],
    );
    write_serialized_quad(&dir);
    same(
        &dir.join("m_mesh.xml"),
        &dir.join("m_mesh.toml"),
        &["flip_normals on an emitter", "flip_normals has no effect"],
    );
    // A PLY's flip_tex_coords (Mitsuba 3.4; false by default) is lancer's flip_v.
    let original = render(&load(&dir.join("m_mesh.toml")));
    let xml = variant(
        &dir,
        "m_mesh.xml",
        &[(
            "<boolean name=\"face_normals\" value=\"true\"/>",
            "<boolean name=\"face_normals\" value=\"true\"/><boolean name=\"flip_tex_coords\" value=\"true\"/>",
        )],
    );
    let toml = variant(
        &dir,
        "m_mesh.toml",
        &[("file = \"tri.ply\"\n", "file = \"tri.ply\"\nflip_v = true\n")],
    );
    same(
        &xml,
        &toml,
        &["flip_normals on an emitter", "flip_normals has no effect"],
    );
    assert_ne!(render(&load(&toml)), original, "flip_v changed nothing");
    std::fs::copy(data("m_mesh.toml"), dir.join("m_mesh.toml")).unwrap();
    // Mitsuba's particle tracer is rendered by BDPT, whose t = 1 strategies are its own.
    let xml = variant(
        &dir,
        "m_mesh.xml",
        &[("<integrator type=\"bdpt\">", "<integrator type=\"ptracer\">")],
    );
    same(
        &xml,
        &dir.join("m_mesh.toml"),
        &[
            "flip_normals on an emitter",
            "flip_normals has no effect",
            "light tracing alone is rendered by lancer's BDPT",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Mitsuba: `fov_axis` x, y, smaller, larger and diagonal (converted to x) on a 4:3 film.
#[test]
fn mitsuba_fov_axes() {
    let dir = stage("m-fov", &[]);
    let xml = std::fs::read_to_string(data("m_fov.xml")).unwrap();
    let toml = std::fs::read_to_string(data("m_fov.toml")).unwrap();
    // tan(fov_x / 2) = tan(fov_d / 2) · width / diagonal = tan(25°) · 16 / 20.
    for (axis, lancer_axis, fov) in [
        ("x", "x", "50.0"),
        ("y", "y", "50.0"),
        ("smaller", "smaller", "50.0"),
        ("larger", "larger", "50.0"),
        ("diagonal", "x", "40.915670839718985"),
    ] {
        let x = dir.join(format!("{axis}.xml"));
        let t = dir.join(format!("{axis}.toml"));
        std::fs::write(&x, xml.replace("value=\"x\"/>", &format!("value=\"{axis}\"/>"))).unwrap();
        std::fs::write(
            &t,
            toml.replace("fov_axis = \"x\"", &format!("fov_axis = \"{lancer_axis}\""))
                .replace("fov = 50.0", &format!("fov = {fov}")),
        )
        .unwrap();
        same(&x, &t, &[]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// pbrt: LookAt, Translate, Rotate, Scale, Transform, ConcatTransform, CoordinateSystem and
/// CoordSysTransform (named, "camera"), AttributeBegin/End, ObjectBegin/End/ObjectInstance,
/// Include, Import, MakeNamedMaterial/NamedMaterial, Camera perspective (fov), Film resolution,
/// Sampler pixelsamples, Integrator path (maxdepth), PixelFilter box; sphere, disk (height),
/// cylinder, trianglemesh; LightSource point (scale); AreaLightSource diffuse (L, scale,
/// twosided); ReverseOrientation; Attribute "shape" defaults.
#[test]
fn pbrt_transforms_instances_includes_and_lights() {
    same(&data("p_xform.pbrt"), &data("p_xform.toml"), &[]);
}

/// pbrt: trianglemesh (N, uv), plymesh, bilinearmesh (noted), loopsubdiv, sphere, disk
/// (innerradius, phimax), cylinder (phimax); Sampler stratified; the default Integrator depth
/// and PixelFilter; LightSource distant and infinite (constant L).
#[test]
fn pbrt_shapes() {
    let dir = stage(
        "p-shapes",
        &[
            "p_shapes.pbrt",
            "p_shapes.toml",
            "p_quad.ply",
            "p_bilinear.ply",
            "p_tet.ply",
            "tri.ply",
        ],
    );
    same(
        &dir.join("p_shapes.pbrt"),
        &dir.join("p_shapes.toml"),
        &["bilinear patches are rendered as two triangles"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// pbrt: Material and MakeNamedMaterial diffuse, conductor (named metal spectra, roughness,
/// remaproughness), dielectric (eta, named glass, rough), thindielectric, coateddiffuse,
/// coatedconductor, diffusetransmission (noted), mix; Texture imagemap, checkerboard, scale,
/// constant; Camera lensradius and focaldistance; Integrator bdpt; PixelFilter gaussian;
/// LightSource spot and infinite (scale).
#[test]
fn pbrt_materials_textures_and_lens() {
    same(
        &data("p_mat.pbrt"),
        &data("p_mat.toml"),
        &["\"diffusetransmission\" is rendered as diffuse reflection only"],
    );
}

/// Copies `name` from the constructs folder into `dir` with each `(from, to)` replaced once.
fn variant(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(data(name)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{name} has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// What lancer approximates renders as the lancer scene the note describes: pbrt's
/// `screenwindow` (the default window; a centred one as a fov; off-centre ones noted) and triangle filter
/// (lancer's tent of radius 1); and Mitsuba's default Beckmann distribution, which lancer
/// has.
#[test]
fn approximations_are_noted_and_render_as_described() {
    let dir = stage("approx", &["p_floor.pbrt", "p_geo.pbrt", "p_floor.ply", "p_tri.ply"]);
    let pbrt = variant(
        &dir,
        "p_xform.pbrt",
        &[
            ("PixelFilter \"box\"", "PixelFilter \"triangle\""),
            (
                "\"float fov\" 40",
                "\"float fov\" 40 \"float screenwindow\" [-1 1 -1 1]",
            ),
        ],
    );
    let toml = variant(&dir, "p_xform.toml", &[("filter = \"box\"", "filter = \"tent\"")]);
    same(&pbrt, &toml, &["the triangle filter is rendered with lancer's tent"]);
    // A centred screenwindow half the default size is a narrower fov: 2·atan(tan(20°)/2); an
    // off-centre one is noted.
    let pbrt = variant(
        &dir,
        "p_xform.pbrt",
        &[(
            "\"float fov\" 40",
            "\"float fov\" 40 \"float screenwindow\" [-0.5 0.5 -0.5 0.5]",
        )],
    );
    let toml = variant(&dir, "p_xform.toml", &[("fov = 40.0", "fov = 20.62820963123639")]);
    same(&pbrt, &toml, &[]);
    let pbrt = variant(
        &dir,
        "p_xform.pbrt",
        &[("\"float fov\" 40", "\"float fov\" 40 \"float screenwindow\" [0 1 -1 1]")],
    );
    assert!(notes(&pbrt)
        .iter()
        .any(|n| n.contains("an off-centre or stretched screenwindow")));
    // Mitsuba's default distribution for rough BSDFs is Beckmann, lancer's is GGX.
    let xml = variant(
        &dir,
        "m_lens.xml",
        &[("<string name=\"distribution\" value=\"ggx\"/>", "")],
    );
    let toml = variant(
        &dir,
        "m_lens.toml",
        &[(
            "preset = \"Cu\"\nalpha = 0.2\n",
            "preset = \"Cu\"\nalpha = 0.2\ndistribution = \"beckmann\"\n",
        )],
    );
    same(&xml, &toml, &["spot falls off linearly"]);
    assert_ne!(
        render(&load(&toml)),
        render(&load(&data("m_lens.toml"))),
        "Beckmann is GGX"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// pbrt: Texture scale of an imagemap (by a colour), mix of two textures with a float amount,
/// with a float checkerboard as the amount, and with a float imagemap as the amount (noted: read
/// per channel).
#[test]
fn pbrt_scale_and_mix_textures() {
    same(
        &data("p_tex.pbrt"),
        &data("p_tex.toml"),
        &["a float image as a mix amount is read by its colour"],
    );
}
