//! Geometric primitives and their ray intersections.
//!
//! Intersection is two-phase (DESIGN.md): `Shape::intersect` only finds the parametric
//! distance `t` and two shape-specific numbers `uv` (barycentrics for triangles, local
//! coordinates for rectangles); `Shape::geometry` then builds the full hit description for
//! the closest hit alone.
//!
//! Scene-level shapes map to these primitives at load time: `rectangle` is a [`Rectangle`]
//! (a parallelogram once transformed), `cube` becomes six rectangles, `sphere` a [`Sphere`],
//! `plane` a [`Plane`], `triangle` a [`Triangle`], `disk` a [`Disk`], `cylinder` a
//! [`Cylinder`], `mesh` a [`MeshInstance`] and `implicit` an [`Implicit`].

mod cylinder;
mod disk;
pub mod implicit;
mod masked;
mod mesh;
pub mod opacity;
mod plane;
mod rectangle;
mod sphere;
mod triangle;

pub use cylinder::Cylinder;
pub use disk::Disk;
pub use implicit::Implicit;
pub use masked::Masked;
pub use mesh::{MeshData, MeshInstance};
pub use opacity::Opacity;
pub use plane::Plane;
pub use rectangle::Rectangle;
pub use sphere::Sphere;
pub use triangle::{Triangle, TriangleRay};

use crate::math::{Aabb, Ray, Vec2, Vec3A};

/// Where a ray hits a primitive, as found by the cheap first phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit point.
    pub t: f32,
    /// Index of the primitive in the scene.
    pub prim: u32,
    /// Shape-specific surface coordinates (barycentrics (b1, b2) for triangles).
    pub uv: Vec2,
    /// Element within the primitive (the triangle of a mesh; 0 otherwise).
    pub sub: u32,
}

/// What a shape's own intersection test reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    /// Ray parameter of the hit point.
    pub t: f32,
    /// Shape-specific surface coordinates.
    pub uv: Vec2,
    /// Element within the shape (the triangle of a mesh; 0 otherwise).
    pub sub: u32,
}

/// The full description of a hit point, built once for the closest hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// The hit point, reprojected onto the surface where possible.
    pub p: Vec3A,
    /// Bound on the absolute rounding error of `p`, per axis.
    pub p_err: Vec3A,
    /// Unit geometric normal, pointing to the shape's outside (sphere, cylinder), its +z side
    /// (rectangle, disk), its given normal (plane) or its counter-clockwise side (triangle).
    pub n: Vec3A,
    /// Unit shading normal (interpolated vertex normals of smooth meshes; `n` otherwise), on
    /// the same side as `n`.
    pub ns: Vec3A,
    /// Surface parameterisation in \[0,1\]².
    pub uv: Vec2,
}

/// A point sampled on a shape's surface, for area lights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaSample {
    /// The point.
    pub p: Vec3A,
    /// Unit normal there, oriented as in [`Geometry::n`].
    pub n: Vec3A,
    /// Density with respect to surface area (1/area for uniform sampling).
    pub pdf_area: f32,
}

/// The closed set of primitives lancer intersects.
#[derive(Clone, Debug)]
pub enum Shape {
    /// A sphere, hit from outside or inside.
    Sphere(Sphere),
    /// An infinite plane.
    Plane(Plane),
    /// A parallelogram: Mitsuba's `rectangle` ([-1,1]² in z = 0) under an affine map.
    Rectangle(Rectangle),
    /// A triangle.
    Triangle(Triangle),
    /// A disk, annulus or sector: Mitsuba's `disk` (unit disk in z = 0) with pbrt's inner
    /// radius and φ_max, under an affine map.
    Disk(Disk),
    /// An open circular cylinder (no caps), Mitsuba's p₀ → p₁ with pbrt's φ_max.
    Cylinder(Cylinder),
    /// An instance of a triangle mesh (its own BVH, shared between instances).
    Mesh(MeshInstance),
    /// An implicit surface F(x, y, z) = 0 clipped to a box.
    Implicit(Implicit),
    /// Another shape under an opacity mask (see [`Masked`]).
    Masked(Box<Masked>),
}

impl Shape {
    /// The parametric distance `t ∈ (0, t_max)` and surface coordinates of the nearest hit.
    ///
    /// The analytic shapes are tested inline (in the BVH's leaf loop); meshes and implicit
    /// surfaces, whose tests are large, go through one out-of-line call, so that their code
    /// and stack frame do not weigh on every rectangle or sphere test.
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeHit> {
        let simple = |h: Option<(f32, Vec2)>| h.map(|(t, uv)| ShapeHit { t, uv, sub: 0 });
        match self {
            Shape::Rectangle(s) => simple(s.intersect(ray, t_max)),
            Shape::Sphere(s) => simple(s.intersect(ray, t_max)),
            Shape::Plane(s) => simple(s.intersect(ray, t_max)),
            Shape::Triangle(s) => simple(s.intersect(ray, t_max)),
            Shape::Disk(s) => simple(s.intersect(ray, t_max)),
            Shape::Cylinder(s) => simple(s.intersect(ray, t_max)),
            Shape::Mesh(_) | Shape::Implicit(_) | Shape::Masked(_) => self.intersect_compound(ray, t_max),
        }
    }

    #[inline(never)]
    fn intersect_compound(&self, ray: &Ray, t_max: f32) -> Option<ShapeHit> {
        match self {
            Shape::Mesh(m) => m.intersect(ray, t_max),
            Shape::Implicit(s) => s.intersect(ray, t_max),
            Shape::Masked(m) => m.intersect(ray, t_max),
            _ => None,
        }
    }

    /// True when the ray hits the shape with 0 < t < t_max (any hit, for shadow rays).
    #[inline(always)]
    pub fn occludes(&self, ray: &Ray, t_max: f32) -> bool {
        match self {
            Shape::Mesh(_) | Shape::Implicit(_) | Shape::Masked(_) => self.occludes_compound(ray, t_max),
            _ => self.intersect(ray, t_max).is_some(),
        }
    }

    #[inline(never)]
    fn occludes_compound(&self, ray: &Ray, t_max: f32) -> bool {
        match self {
            Shape::Mesh(m) => m.occludes(ray, t_max),
            Shape::Implicit(s) => s.occludes(ray, t_max),
            Shape::Masked(m) => m.occludes(ray, t_max),
            _ => self.intersect(ray, t_max).is_some(),
        }
    }

    /// The full geometry of a hit found by `intersect`.
    pub fn geometry(&self, ray: &Ray, hit: &ShapeHit) -> Geometry {
        match self {
            Shape::Sphere(s) => s.geometry(ray, hit.t),
            Shape::Plane(s) => s.geometry(ray, hit.t),
            Shape::Rectangle(s) => s.geometry(hit.uv),
            Shape::Triangle(s) => s.geometry(hit.uv),
            Shape::Disk(s) => s.geometry(hit.uv),
            Shape::Cylinder(s) => s.geometry(ray, hit.t),
            Shape::Mesh(m) => m.geometry(hit),
            Shape::Implicit(s) => s.geometry(ray, hit),
            Shape::Masked(m) => m.geometry(ray, hit),
        }
    }

    /// Bounding box; `None` for unbounded shapes (planes).
    pub fn bounds(&self) -> Option<Aabb> {
        match self {
            Shape::Sphere(s) => Some(s.bounds()),
            Shape::Plane(_) => None,
            Shape::Rectangle(s) => Some(s.bounds()),
            Shape::Triangle(s) => Some(s.bounds()),
            Shape::Disk(s) => Some(s.bounds()),
            Shape::Cylinder(s) => Some(s.bounds()),
            Shape::Mesh(m) => Some(m.bounds),
            Shape::Implicit(s) => Some(s.bounds()),
            Shape::Masked(m) => m.shape.bounds(),
        }
    }

    /// Surface area (infinite for planes).
    pub fn area(&self) -> f32 {
        match self {
            Shape::Sphere(s) => s.area(),
            Shape::Plane(_) => f32::INFINITY,
            Shape::Rectangle(s) => s.area(),
            Shape::Triangle(s) => s.area(),
            Shape::Disk(s) => s.area(),
            Shape::Cylinder(s) => s.area(),
            Shape::Mesh(m) => m.area(),
            // Not known in closed form; implicit surfaces do not emit (refused when loading).
            Shape::Implicit(_) => f32::INFINITY,
            Shape::Masked(m) => m.shape.area(),
        }
    }

    /// A point distributed uniformly by area; `None` for planes.
    pub fn sample_area(&self, u: Vec2) -> Option<AreaSample> {
        match self {
            Shape::Sphere(s) => Some(s.sample_area(u)),
            Shape::Plane(_) => None,
            Shape::Rectangle(s) => Some(s.sample_area(u)),
            Shape::Triangle(s) => Some(s.sample_area(u)),
            Shape::Disk(s) => Some(s.sample_area(u)),
            Shape::Cylinder(s) => Some(s.sample_area(u)),
            Shape::Mesh(m) => m.sample_area(u),
            Shape::Implicit(_) => None,
            Shape::Masked(m) => m.shape.sample_area(u),
        }
    }

    /// A short lowercase name for messages and `lancer info`.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Sphere(_) => "sphere",
            Shape::Plane(_) => "plane",
            Shape::Rectangle(_) => "rectangle",
            Shape::Triangle(_) => "triangle",
            Shape::Disk(_) => "disk",
            Shape::Cylinder(_) => "cylinder",
            Shape::Mesh(_) => "mesh",
            Shape::Implicit(_) => "implicit",
            Shape::Masked(m) => m.shape.kind(),
        }
    }
}
