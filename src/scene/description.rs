//! The scene file format: serde types that mirror the TOML text one to one.
//!
//! Every table is `deny_unknown_fields`, so a misspelt key is an error at its line. Tagged
//! families (camera, integrator, materials, shapes, lights) carry a `type` key, dispatched by
//! `parse.rs` so that errors inside them keep their exact position. `load.rs` turns these into
//! the render-ready [`crate::scene::Scene`].

pub use super::bidir_desc::*;
pub use super::material_desc::*;
pub use super::photon_desc::*;
use super::values::{Bounded, Direction, Finite, Fov, NonNegative, Point3, Positive, SweepAngle};
use crate::camera::FovAxis;
use crate::film::Filter;
use serde::Deserialize;
use std::ops::Range;
use toml::Spanned;

/// A whole scene file.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDesc {
    /// `[camera]`.
    pub camera: Located<CameraDesc>,
    /// `[film]`.
    pub film: Located<FilmDesc>,
    /// `[integrator]`.
    pub integrator: IntegratorDesc,
    /// `[sampler]` (default: Sobol).
    pub sampler: crate::sampling::SamplerKind,
    /// `[materials.NAME]`, in file order.
    pub materials: Vec<NamedMaterial>,
    /// `[[shapes]]`, in file order.
    pub shapes: Vec<Located<ShapeDesc>>,
    /// `[[lights]]`, in file order.
    pub lights: Vec<Located<LightDesc>>,
}

/// A material with its name (and the name's position).
pub type NamedMaterial = (Spanned<String>, Located<MaterialDesc>);

/// A value with the byte range of its table in the file, for errors found after parsing.
#[derive(Clone, Debug, PartialEq)]
pub struct Located<T> {
    /// Byte range in the source.
    pub span: Range<usize>,
    /// The value.
    pub value: T,
}

/// `type` of `[camera]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraKind {
    /// Pinhole.
    Perspective,
    /// Thin lens with depth of field.
    ThinLens,
}

/// `[camera]`: placed by `origin`/`target`/`up` or by `to_world`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// Filled in from `type`.
    #[serde(skip, default = "default_camera_kind")]
    pub kind: CameraKind,
    /// Eye position.
    pub origin: Option<Point3>,
    /// Point looked at.
    pub target: Option<Point3>,
    /// Up direction (default +y).
    pub up: Option<Direction>,
    /// Camera → world instead of origin/target/up (Mitsuba camera space: +z forward, +x left).
    pub to_world: Option<Spanned<TransformDesc>>,
    /// Field of view in degrees (default 39.3, the Cornell box's).
    #[serde(default = "default_fov")]
    pub fov: Fov,
    /// Axis along which `fov` is measured.
    #[serde(default = "default_fov_axis")]
    pub fov_axis: FovAxis,
    /// Lens radius (thin lens only).
    pub aperture_radius: Option<Spanned<NonNegative>>,
    /// Distance in focus (thin lens only).
    pub focus_distance: Option<Spanned<Positive>>,
}

fn default_camera_kind() -> CameraKind {
    CameraKind::Perspective
}
fn default_fov() -> Fov {
    Fov(39.3)
}
fn default_fov_axis() -> FovAxis {
    FovAxis::Smaller
}

/// The largest image side accepted.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// The largest sample count per pixel accepted.
pub const MAX_SPP: u32 = 1 << 20;

/// `[film]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmDesc {
    /// Width in pixels (default 640).
    #[serde(default = "default_width")]
    pub width: Bounded<1, MAX_IMAGE_SIDE>,
    /// Height in pixels (default 480).
    #[serde(default = "default_height")]
    pub height: Bounded<1, MAX_IMAGE_SIDE>,
    /// Samples per pixel (default 16).
    #[serde(default = "default_spp")]
    pub spp: Bounded<1, MAX_SPP>,
    /// Pixel filter (default box).
    #[serde(default)]
    pub filter: Filter,
    /// Adaptive sampling: the error at which a pixel stops before `spp` (see
    /// `film::adaptive`; `--adaptive-threshold` overrides it). Off when absent.
    #[serde(default)]
    pub adaptive_threshold: Option<Positive>,
    /// With `adaptive_threshold`: samples every pixel gets first (default 16).
    #[serde(default = "default_min_spp")]
    pub min_spp: Bounded<1, MAX_SPP>,
    /// Spectral rendering: four sampled wavelengths per camera sample (default false: RGB).
    #[serde(default)]
    pub spectral: bool,
}

impl Default for FilmDesc {
    fn default() -> Self {
        Self {
            width: default_width(),
            height: default_height(),
            spp: default_spp(),
            filter: Filter::Box,
            adaptive_threshold: None,
            min_spp: default_min_spp(),
            spectral: false,
        }
    }
}

fn default_min_spp() -> Bounded<1, MAX_SPP> {
    Bounded(16)
}

fn default_width() -> Bounded<1, MAX_IMAGE_SIDE> {
    Bounded(640)
}
fn default_height() -> Bounded<1, MAX_IMAGE_SIDE> {
    Bounded(480)
}
fn default_spp() -> Bounded<1, MAX_SPP> {
    Bounded(16)
}

/// `type` of `[integrator]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Whitted-style recursive ray tracing.
    Whitted,
    /// Path tracing.
    Path,
    /// Direct illumination.
    Direct,
    /// Ambient occlusion.
    Ao,
    /// Shading normals view.
    Normals,
    /// Albedo view.
    Albedo,
    /// Photon mapping.
    Photon,
    /// Stochastic progressive photon mapping.
    Sppm,
    /// Bidirectional path tracing.
    Bdpt,
    /// Metropolis light transport.
    Mlt,
    /// Radiosity.
    Radiosity,
}

/// `[integrator]` (default: Whitted).
#[derive(Clone, Debug, PartialEq)]
pub enum IntegratorDesc {
    /// Whitted ray tracing.
    Whitted(WhittedDesc),
    /// Path tracing.
    Path(PathDesc),
    /// Direct illumination.
    Direct(DirectDesc),
    /// Ambient occlusion.
    Ao(AoDesc),
    /// Normals view.
    Normals(EmptyDesc),
    /// Albedo view.
    Albedo(EmptyDesc),
    /// Photon mapping.
    Photon(PhotonDesc),
    /// Stochastic progressive photon mapping.
    Sppm(SppmDesc),
    /// Bidirectional path tracing.
    Bdpt(BdptDesc),
    /// Metropolis light transport.
    Mlt(MltDesc),
    /// Radiosity, with the table's place for errors found once the geometry is known.
    Radiosity(Located<super::radiosity_desc::RadiosityDesc>),
}

/// Path tracing: `max_depth` (−1 = unlimited, default −1; 1 = direct light only), `rr_depth`
/// (bounces before Russian roulette, default 5).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathDesc {
    /// Most scattering events, −1 for no limit.
    #[serde(default = "unlimited")]
    pub max_depth: Spanned<i64>,
    /// Bounces before Russian roulette.
    #[serde(default = "five")]
    pub rr_depth: Bounded<0, 100000>,
}

fn unlimited() -> Spanned<i64> {
    Spanned::new(0..0, -1)
}
fn five() -> Bounded<0, 100000> {
    Bounded(5)
}

/// Direct illumination: `emitter_samples` (1) and `bsdf_samples` (1) per camera sample.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectDesc {
    /// Light samples.
    #[serde(default = "one_sample")]
    pub emitter_samples: Bounded<0, 4096>,
    /// BSDF samples.
    #[serde(default = "one_sample")]
    pub bsdf_samples: Bounded<0, 4096>,
}

fn one_sample() -> Bounded<0, 4096> {
    Bounded(1)
}

/// Ambient occlusion: `samples` (1), `max_distance` (∞).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AoDesc {
    /// Occlusion rays per camera sample.
    #[serde(default = "one_ao")]
    pub samples: Bounded<1, 4096>,
    /// Largest distance that occludes.
    pub max_distance: Option<Positive>,
}

fn one_ao() -> Bounded<1, 4096> {
    Bounded(1)
}

/// Parameters of `type = "whitted"`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WhittedDesc {
    /// Longest chain of specular bounces after the camera ray (default 8).
    #[serde(default = "default_depth")]
    pub max_depth: Bounded<0, 1000>,
    /// Shadow rays per area light at each diffuse hit (default 1).
    #[serde(default = "default_light_samples")]
    pub light_samples: Bounded<1, 4096>,
}

impl Default for WhittedDesc {
    fn default() -> Self {
        Self {
            max_depth: default_depth(),
            light_samples: default_light_samples(),
        }
    }
}

fn default_depth() -> Bounded<0, 1000> {
    Bounded(8)
}
fn default_light_samples() -> Bounded<1, 4096> {
    Bounded(1)
}

/// `type` of a shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    /// Sphere.
    Sphere,
    /// Infinite plane.
    Plane,
    /// [-1,1]² in z = 0, facing +z.
    Rectangle,
    /// [-1,1]³.
    Cube,
    /// One triangle.
    Triangle,
    /// A disk, annulus or sector in z = 0, facing +z.
    Disk,
    /// An open cylinder from `p0` to `p1`.
    Cylinder,
    /// A triangle mesh from an OBJ, PLY or glTF file.
    Mesh,
    /// An implicit surface F(x, y, z) = 0.
    Implicit,
}

/// Keys every shape accepts.
#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ShapeCommon {
    /// Name of a `[materials.NAME]` (default: diffuse, reflectance 0.5).
    pub material: Option<Spanned<String>>,
    /// Emitted radiance, `[r, g, b]` or a spectrum: makes the shape an area light.
    pub emission: Option<Spanned<super::spectrum_desc::EmissionDesc>>,
    /// Emit from both sides.
    #[serde(default)]
    pub two_sided: bool,
    /// Object → world.
    pub to_world: Option<Spanned<TransformDesc>>,
    /// An opacity mask: α from 0 (absent) to 1 (opaque, the default) over the surface.
    pub opacity: Option<Spanned<super::opacity_desc::OpacityDesc>>,
}

/// `[[shapes]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeDesc {
    /// Keys common to all shapes.
    pub common: ShapeCommon,
    /// The geometry.
    pub geometry: GeometryDesc,
}

/// The shape-specific keys.
#[derive(Clone, Debug, PartialEq)]
pub enum GeometryDesc {
    /// `center` (origin), `radius` (1).
    Sphere(SphereDesc),
    /// `point` (origin), `normal` (+z).
    Plane(PlaneDesc),
    /// No keys of its own.
    Rectangle(EmptyDesc),
    /// No keys of its own.
    Cube(EmptyDesc),
    /// `vertices`.
    Triangle(TriangleDesc),
    /// `radius` (1), `inner_radius` (0), `phi_max` (360°).
    Disk(DiskDesc),
    /// `p0` (origin), `p1` (+z), `radius` (1), `phi_max` (360°).
    Cylinder(CylinderDesc),
    /// `file`, `smooth`, `use_mtl`.
    Mesh(MeshDesc),
    /// `field`, `function`, `bounds`, `march`, … (see `implicit_desc.rs`).
    Implicit(Box<super::implicit_desc::ImplicitDesc>),
}

/// Mesh keys.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshDesc {
    /// `.obj`, `.ply`, `.gltf` or `.glb`, relative to the scene file.
    pub file: Spanned<String>,
    /// Shade with interpolated vertex normals (computed, area-weighted, when the file has none).
    #[serde(default)]
    pub smooth: bool,
    /// Use the file's materials (OBJ/MTL `Kd`, glTF base colour) as diffuse reflectances; faces
    /// without one keep the shape's `material`.
    #[serde(default)]
    pub use_mtl: bool,
    /// Loop subdivision levels (0: none): the mesh becomes the limit surface of its control
    /// mesh (`mesh::subdivide`), smooth-shaded with the limit surface's normals; its uvs and
    /// file materials are carried through.
    #[serde(default = "no_subdivision")]
    pub subdivision: super::values::Bounded<0, 10>,
    /// Use 1 − v for the file's v (Mitsuba's `flip_tex_coords`): for files whose v runs
    /// from the image's top.
    #[serde(default)]
    pub flip_v: bool,
}

fn no_subdivision() -> super::values::Bounded<0, 10> {
    super::values::Bounded(0)
}

/// Sphere keys.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereDesc {
    /// Centre.
    #[serde(default = "origin")]
    pub center: Point3,
    /// Radius.
    #[serde(default = "unit")]
    pub radius: Positive,
}

/// Plane keys.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneDesc {
    /// A point on the plane.
    #[serde(default = "origin")]
    pub point: Point3,
    /// Normal (need not be unit length).
    #[serde(default = "plus_z")]
    pub normal: Direction,
}

/// Triangle keys.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TriangleDesc {
    /// Three vertices, counter-clockwise seen from the front.
    pub vertices: Spanned<[Point3; 3]>,
}

/// Disk keys: the annular sector r_inner ≤ ρ ≤ r, 0 ≤ φ ≤ φ_max of the plane z = 0, facing +z.
/// Mitsuba's `disk` is the default (its size comes from `to_world`); pbrt-v4's `disk`
/// (`radius`, `innerradius`, `phimax`, `height`) maps key for key, `height` as a translation
/// along z before its transform.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiskDesc {
    /// Outer radius r.
    #[serde(default = "unit")]
    pub radius: Positive,
    /// Inner radius (0: a whole disk), less than `radius`.
    #[serde(default = "zero_spanned")]
    pub inner_radius: Spanned<NonNegative>,
    /// φ_max in degrees, in (0, 360].
    #[serde(default = "full_turn")]
    pub phi_max: SweepAngle,
}

/// Cylinder keys: the open cylinder (no caps) of radius r around the segment `p0` → `p1`,
/// normals outwards, φ measured from the first axis of Mitsuba's frame around p1 − p0 (+x for
/// an axis along +z). Mitsuba's `cylinder` (`p0`, `p1`, `radius`) maps key for key; pbrt-v4's
/// (`radius`, `zmin`, `zmax`, `phimax`) is `p0 = [0, 0, zmin]`, `p1 = [0, 0, zmax]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderDesc {
    /// One end of the axis (φ's frame starts here, z = 0).
    #[serde(default = "origin")]
    pub p0: Point3,
    /// The other end, distinct from `p0`.
    #[serde(default = "plus_z_spanned")]
    pub p1: Spanned<Point3>,
    /// Radius.
    #[serde(default = "unit")]
    pub radius: Positive,
    /// φ_max in degrees, in (0, 360].
    #[serde(default = "full_turn")]
    pub phi_max: SweepAngle,
}

fn zero_spanned() -> Spanned<NonNegative> {
    Spanned::new(0..0, NonNegative(0.0))
}
fn plus_z_spanned() -> Spanned<Point3> {
    Spanned::new(0..0, Point3([0.0, 0.0, 1.0]))
}
fn full_turn() -> SweepAngle {
    SweepAngle(360.0)
}

/// A shape with no keys of its own.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmptyDesc {}

fn origin() -> Point3 {
    Point3([0.0; 3])
}
pub(super) fn unit() -> Positive {
    Positive(1.0)
}
fn plus_z() -> Direction {
    Direction([0.0, 0.0, 1.0])
}

/// `type` of a light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightKind {
    /// Isotropic point light.
    Point,
    /// Cone of light.
    Spot,
    /// Parallel light (sun).
    Directional,
    /// Constant environment.
    Constant,
    /// Environment map from an image.
    Envmap,
}

/// `[[lights]]`.
#[derive(Clone, Debug, PartialEq)]
pub enum LightDesc {
    /// `type = "point"`.
    Point(PointLightDesc),
    /// `type = "spot"`.
    Spot(SpotLightDesc),
    /// `type = "directional"`.
    Directional(DirectionalLightDesc),
    /// `type = "constant"`.
    Constant(ConstantLightDesc),
    /// `type = "envmap"`.
    Envmap(EnvmapDesc),
}

/// Environment map: `file` (`.exr`, `.hdr` or `.png`, relative to the scene), `mapping`
/// (`"latlong"`, +y up, or `"equal_area"`, a square pbrt-v4 map), `scale` (1), `to_world` (a
/// rotation of the map).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvmapDesc {
    /// The image.
    pub file: Spanned<String>,
    /// How the image covers the sphere.
    #[serde(default)]
    pub mapping: EnvmapMapping,
    /// Radiance scale.
    #[serde(default = "unit")]
    pub scale: Positive,
    /// Map → world.
    pub to_world: Option<Spanned<TransformDesc>>,
}

/// `mapping` of an environment map.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnvmapMapping {
    /// Latitude–longitude (Mitsuba's), the default.
    #[default]
    #[serde(rename = "latlong")]
    LatLong,
    /// Clarberg's equal-area octahedral map of a square image (pbrt-v4).
    EqualArea,
}

/// Spot light: `position`, `target` (or `direction`), `intensity` on the axis, `cutoff_angle`
/// (half-angle, degrees, default 20) and `falloff_start` (degrees, default ¾ of the cutoff).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpotLightDesc {
    /// Position.
    pub position: Point3,
    /// A point on the axis.
    pub target: Option<Point3>,
    /// The axis direction (instead of `target`).
    pub direction: Option<Direction>,
    /// Intensity on the axis (W/sr, default 1).
    #[serde(default = "white_emission")]
    pub intensity: Spanned<super::spectrum_desc::EmissionDesc>,
    /// Half-angle of the cone in degrees.
    #[serde(default = "twenty")]
    pub cutoff_angle: Positive,
    /// Angle where the falloff starts, in degrees.
    pub falloff_start: Option<NonNegative>,
}

fn twenty() -> Positive {
    Positive(20.0)
}

/// Directional light: `direction` the light travels in, `irradiance` (W/m², default 1).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectionalLightDesc {
    /// Direction of travel.
    pub direction: Direction,
    /// Irradiance on a surface facing the light.
    #[serde(default = "white_emission")]
    pub irradiance: Spanned<super::spectrum_desc::EmissionDesc>,
}

/// Constant environment: `radiance` from every direction (default 1).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantLightDesc {
    /// Radiance.
    #[serde(default = "white_emission")]
    pub radiance: Spanned<super::spectrum_desc::EmissionDesc>,
}

/// Point light keys.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointLightDesc {
    /// Position.
    pub position: Point3,
    /// Radiant intensity in W/sr (default 1).
    #[serde(default = "white_emission")]
    pub intensity: Spanned<super::spectrum_desc::EmissionDesc>,
}

fn white_emission() -> Spanned<super::spectrum_desc::EmissionDesc> {
    Spanned::new(0..0, super::spectrum_desc::EmissionDesc::Rgb([1.0; 3]))
}

/// `to_world`: one step `{ matrix = … }` or a list of steps applied in the order written.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformDesc(pub Vec<TransformStep>);

/// One step of a `to_world`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TransformStep {
    /// Move by a vector.
    Translate(Point3),
    /// Scale by one number or per axis.
    Scale(ScaleDesc),
    /// Rotate by `angle` degrees about `axis` (right-handed).
    Rotate(RotateDesc),
    /// A 4×4 row-major matrix whose last row is [0, 0, 0, 1].
    Matrix([[Finite; 4]; 4]),
    /// Mitsuba's look_at: +z towards `target`, +y near `up`, +x = up × z, at `origin`.
    LookAt(LookAtDesc),
}

/// A uniform or per-axis scale.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum ScaleDesc {
    /// Uniform.
    Uniform(f32),
    /// Per axis.
    PerAxis([f32; 3]),
}

/// `rotate = { axis, angle }`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotateDesc {
    /// Axis (need not be unit length).
    pub axis: Direction,
    /// Angle in degrees.
    pub angle: Finite,
}

/// `look_at = { origin, target, up }`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookAtDesc {
    /// Eye.
    pub origin: Point3,
    /// Looked-at point.
    pub target: Point3,
    /// Up direction.
    #[serde(default = "plus_y")]
    pub up: Direction,
}

fn plus_y() -> Direction {
    Direction([0.0, 1.0, 0.0])
}

impl<'de> Deserialize<'de> for TransformDesc {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = TransformDesc;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a transform step such as { translate = [x, y, z] } or a list of them")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut s: A) -> Result<TransformDesc, A::Error> {
                let mut steps = Vec::new();
                while let Some(step) = s.next_element()? {
                    steps.push(step);
                }
                Ok(TransformDesc(steps))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, m: A) -> Result<TransformDesc, A::Error> {
                let step = TransformStep::deserialize(serde::de::value::MapAccessDeserializer::new(m))?;
                Ok(TransformDesc(vec![step]))
            }
        }
        d.deserialize_any(V)
    }
}
