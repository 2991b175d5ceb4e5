//! Opacity masks (`opacity` on a shape): what the camera sees through a masked surface and
//! the light that passes it, against closed forms, for the analytic shapes and for meshes
//! (whose mask is applied inside the BVH's SIMD leaf tests).

mod common;
use common::{mean_and_se, render_scene, scene};

/// A camera looking down −z at a black (reflectance 0) shape in front of a white sky.
fn sky_scene(shape: &str) -> String {
    format!(
        r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov = 20.0

[film]
width = 32
height = 32

[integrator]
type = "path"
max_depth = 4

[materials.black]
type = "diffuse"
reflectance = 0.0

[[lights]]
type = "constant"
radiance = 1.0

{shape}
"#
    )
}

/// Mean and standard error of the pixels' first channel.
fn image_mean(src: &str, spp: u32) -> (f64, f64) {
    let film = render_scene(&scene(src), spp, 2, 7);
    let px: Vec<f64> = film.pixels().iter().map(|p| p.to_array()[0] as f64).collect();
    mean_and_se(&px)
}

/// Every pixel's first channel.
fn pixels(src: &str, spp: u32) -> Vec<f32> {
    render_scene(&scene(src), spp, 2, 7)
        .pixels()
        .iter()
        .map(|p| p.to_array()[0])
        .collect()
}

fn assert_close(what: &str, (m, se): (f64, f64), want: f64) {
    assert!(se < 0.02, "{what}: standard error {se} too large for the test");
    assert!(
        (m - want).abs() < 4.0 * se + 1e-6,
        "{what}: mean {m} ± {se}, expected {want}"
    );
}

/// A black rectangle filling the view with α = 0.25 lets 3/4 of the sky through; α = 0 hides
/// it entirely (the image is the sky, exactly), α = 1 is an opaque black card.
#[test]
fn the_camera_sees_through_a_fraction_one_minus_alpha() {
    let card = |a: &str| {
        sky_scene(&format!(
            "[[shapes]]\ntype = \"rectangle\"\nmaterial = \"black\"\nopacity = {a}\nto_world = [{{ scale = 3.0 }}]\n"
        ))
    };
    assert_close("α 0.25", image_mean(&card("0.25"), 16), 0.75);
    assert!(pixels(&card("0.0"), 2).iter().all(|&p| p == 1.0), "α 0 is invisible");
    assert!(pixels(&card("1.0"), 2).iter().all(|&p| p == 0.0), "α 1 is opaque");
}

/// A sphere is crossed twice: each side keeps the ray with probability α on its own, so a
/// black sphere of α = 0.5 covering the view transmits (1 − α)² = 1/4.
#[test]
fn both_sides_of_a_sphere_and_a_cylinder_are_masked() {
    let sphere = sky_scene(
        "[[shapes]]\ntype = \"sphere\"\nradius = 3.0\ncenter = [0.0, 0.0, -3.0]\nmaterial = \"black\"\nopacity = 0.5\n",
    );
    // Seen from inside: the camera at z = 4 is outside; a sphere of radius 3 around z = −3
    // covers the view (fov 20° at distance 7 spans ±1.2).
    assert_close("sphere", image_mean(&sphere, 32), 0.25);
    let cylinder = sky_scene(
        "[[shapes]]\ntype = \"cylinder\"\np0 = [0.0, -5.0, -3.0]\np1 = [0.0, 5.0, -3.0]\nradius = 3.0\nmaterial = \"black\"\nopacity = 0.5\n",
    );
    assert_close("cylinder", image_mean(&cylinder, 32), 0.25);
}

/// A two-triangle mesh quad with uvs and an RGBA PNG mask, transparent on its left half and
/// opaque on its right: the left of the image is the sky and the right is black, exactly,
/// away from the bilinear seam. The same mask by luminance of a grey image gives the same.
#[test]
fn a_mesh_takes_its_mask_from_an_image_at_its_uvs() {
    let dir = std::env::temp_dir().join(format!("lancer-opacity-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("quad.obj"),
        "v -3 -3 0\nv 3 -3 0\nv 3 3 0\nv -3 3 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n",
    )
    .unwrap();
    let write_png = |name: &str, colour: png::ColorType, px: &dyn Fn(u32) -> Vec<u8>| {
        let f = std::fs::File::create(dir.join(name)).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), 8, 8);
        enc.set_color(colour);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        let data: Vec<u8> = (0..64).flat_map(|i| px(i % 8)).collect();
        w.write_image_data(&data).unwrap();
    };
    write_png("rgba.png", png::ColorType::Rgba, &|x| {
        vec![200, 10, 10, if x < 4 { 0 } else { 255 }]
    });
    write_png("grey.png", png::ColorType::Grayscale, &|x| {
        vec![if x < 4 { 0 } else { 255 }]
    });
    for (file, channel) in [("rgba.png", "auto"), ("rgba.png", "alpha"), ("grey.png", "luminance")] {
        let src = sky_scene(&format!(
            "[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"black\"\nopacity = {{ type = \"bitmap\", file = \"{}\", channel = \"{channel}\" }}\n",
            dir.join("quad.obj").display(),
            dir.join(file).display(),
        ));
        let px = pixels(&src, 4);
        // The view spans x = ±0.705 (u = (x + 3)/6); the bilinear ramp between the mask's
        // pixels 3 and 4 runs from u = 0.4375 to 0.5625: columns 7.5 to 24.5.
        for y in 0..32 {
            for x in 0..32 {
                let p = px[y * 32 + x];
                if x < 7 {
                    assert_eq!(p, 1.0, "{file} {channel}: ({x}, {y}) should see the sky");
                } else if x >= 25 {
                    assert_eq!(p, 0.0, "{file} {channel}: ({x}, {y}) should see the card");
                }
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The floor under a masked card, lit by an area light above it, receives 1 − α of the light
/// it gets without the card: shadow rays pass masked rectangles and meshes as camera rays do.
/// The camera is below the card, so it sees only the floor.
#[test]
fn shadows_of_a_masked_card_pass_one_minus_alpha() {
    let base = |card: &str| {
        format!(
            r#"
[camera]
type = "perspective"
origin = [0.0, 0.5, 0.0]
target = [0.0, 0.0, -0.01]
fov = 40.0

[film]
width = 24
height = 24

[integrator]
type = "direct"

[[shapes]]
type = "rectangle"
to_world = [{{ scale = 4.0 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = -90.0 }} }}]

[[shapes]]
type = "rectangle"
emission = 4.0
to_world = [{{ scale = 0.5 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = 90.0 }} }}, {{ translate = [0.0, 2.0, 0.0] }}]

{card}
"#
        )
    };
    let open = image_mean(&base(""), 64);
    let dir = std::env::temp_dir().join(format!("lancer-opacity-shadow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("card.obj"),
        "v -10 1 -10\nv 10 1 -10\nv 10 1 10\nv -10 1 10\nf 1 3 2\nf 1 4 3\n",
    )
    .unwrap();
    let rect = "[[shapes]]\ntype = \"rectangle\"\nopacity = 0.4\nto_world = [{ scale = 10.0 }, { rotate = { axis = [1.0, 0.0, 0.0], angle = -90.0 } }, { translate = [0.0, 1.0, 0.0] }]\n".to_string();
    let mesh = format!(
        "[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nopacity = 0.4\n",
        dir.join("card.obj").display()
    );
    for (what, card) in [("rectangle", rect), ("mesh", mesh)] {
        let (m, se) = image_mean(&base(&card), 64);
        let want = 0.6 * open.0;
        let se = (se * se + 0.36 * open.1 * open.1).sqrt();
        assert!(
            (m - want).abs() < 4.0 * se,
            "{what}: {m} ± {se}, expected 0.6 × {} = {want}",
            open.0
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The same ray gets the same answer however often it is asked: renders with masks are
/// deterministic across thread counts.
#[test]
fn masked_renders_do_not_depend_on_the_thread_count() {
    let src = sky_scene(
        "[[shapes]]\ntype = \"sphere\"\nradius = 0.6\nmaterial = \"black\"\nopacity = { type = \"checkerboard\", value0 = 0.3, value1 = 1.0, scale = 5.0 }\n",
    );
    let s = scene(&src);
    let a = render_scene(&s, 4, 1, 3).pixels();
    let b = render_scene(&s, 4, 2, 3).pixels();
    assert_eq!(a, b);
}

/// Mitsuba's `mask` BSDF (a constant and a bitmap opacity) and pbrt's shape `alpha` (a
/// constant and a float checkerboard texture) import as lancer's `opacity`: each scene renders
/// bit-identically to the TOML written by hand beside it (tests/data/import/box.* plus masked
/// shapes).
#[test]
fn imported_masks_render_as_the_lancer_scene_they_mean() {
    use lancer::scene::import::{load_any, ImportOptions};
    use lancer::scene::LoadOptions;
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/import");
    let dir = std::env::temp_dir().join(format!("lancer-opacity-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(data.join("floor.ply"), dir.join("floor.ply")).unwrap();
    {
        let f = std::fs::File::create(dir.join("mask.png")).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), 4, 4);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let px: Vec<u8> = (0..16).map(|i| if (i + i / 4) % 2 == 0 { 255 } else { 40 }).collect();
        enc.write_header().unwrap().write_image_data(&px).unwrap();
    }
    let read = |name: &str| std::fs::read_to_string(data.join(name)).unwrap();
    let xml = read("box.xml").replace(
        "</scene>",
        r#"    <bsdf type="mask" id="card">
        <float name="opacity" value="0.35"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.5, 0.2"/></bsdf>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.5"/><translate z="0.8"/></transform>
        <ref id="card"/>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.4" y="0.2" z="0"/>
        <float name="radius" value="0.3"/>
        <bsdf type="mask">
            <texture type="bitmap" name="opacity"><string name="filename" value="mask.png"/></texture>
            <bsdf type="diffuse"/>
        </bsdf>
    </shape>
</scene>"#,
    );
    let toml = read("box.toml")
        + r#"
[materials.card]
type = "diffuse"
reflectance = [0.2, 0.5, 0.2]

[materials.inner]
type = "diffuse"
reflectance = 0.5

[[shapes]]
type = "rectangle"
material = "card"
opacity = 0.35
to_world = [{ scale = 0.5 }, { translate = [0.0, 0.0, 0.8] }]

[[shapes]]
type = "sphere"
center = [-0.4, 0.2, 0.0]
radius = 0.3
material = "inner"
# Mitsuba reads a texture for a float by its luminance, with v = 0 at the image's top row.
opacity = { type = "bitmap", file = "mask.png", channel = "luminance", to_uv = [[1.0, 0.0, 0.0], [0.0, -1.0, 1.0]] }
"#;
    let pbrt = read("box.pbrt")
        + r#"
Texture "holes" "float" "checkerboard" "float uscale" 4 "float vscale" 4 "float tex1" 1 "float tex2" 0
AttributeBegin
  Translate -0.4 0.2 0
  Shape "sphere" "float radius" 0.3 "float alpha" 0.35
AttributeEnd
AttributeBegin
  Translate 0 0 0.8
  Shape "disk" "float radius" 0.5 "texture alpha" "holes"
AttributeEnd
"#;
    let tomlp = read("boxp.toml")
        + r#"
[[shapes]]
type = "sphere"
radius = 0.3
material = "white"     # the graphics state's NamedMaterial
opacity = 0.35
to_world = { translate = [-0.4, 0.2, 0.0] }

[[shapes]]
type = "disk"
radius = 0.5
material = "white"
opacity = { type = "checkerboard", value0 = 1.0, value1 = 0.0, scale = 4.0 }
to_world = { translate = [0.0, 0.0, 0.8] }
"#;
    let render = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let (scene, notes) = load_any(&path, &LoadOptions::default(), &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let _ = notes;
        assert!(
            scene
                .shapes
                .iter()
                .filter(|s| matches!(s, lancer::shape::Shape::Masked(_)))
                .count()
                == 2,
            "{name}: two masked shapes"
        );
        render_scene(&scene, 8, 2, 7).pixels()
    };
    let differ = |a: &[lancer::spectrum::Spectrum], b: &[lancer::spectrum::Spectrum]| {
        a.iter().zip(b).filter(|(x, y)| x != y).count()
    };
    let (a, b) = (render("m.xml", &xml), render("m.toml", &toml));
    assert_eq!(differ(&a, &b), 0, "the Mitsuba scene and its TOML differ");
    let (c, d) = (render("p.pbrt", &pbrt), render("p.toml", &tomlp));
    assert_eq!(differ(&c, &d), 0, "the pbrt scene and its TOML differ");
    std::fs::remove_dir_all(&dir).ok();
}
