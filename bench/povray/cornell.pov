// cornell.pov: POV-Ray 3.7 version of lancer's default scene (scenes/cornell.toml), made for a
// timing comparison (see compare.sh and README.md in this folder). The goal is that each camera ray
// does about the same work in both renderers: the same objects, materials, lights and trace
// depth. Matching the brightness is secondary, but the light colours below are scaled so that the
// image comes out close to lancer's.
//
// Coordinates: lancer is right-handed and POV-Ray is left-handed. Every z coordinate from
// cornell.toml is negated here (a mirror in z), so the picture is the same: lancer's camera at
// z = +3.9 looking down -z becomes POV's camera at z = -3.9 looking down +z, and the back wall at
// z = -1 becomes z = +1. When you mirror z, a rotation about x or y changes sign. A rotation about z does not.
//
// Run it with: povray +Icornell.pov +W400 +H400 +A0.0 +AM1 +R4 +J1.0 ...
// (see compare.sh). AREA_N may be set on the command line (Declare=AREA_N=1). See the area light
// below.

#version 3.7;

global_settings {
  assumed_gamma 1.0     // linear working space, like lancer
  max_trace_level 8     // lancer: [integrator] max_depth = 8. POV counts the camera ray as level 1
  adc_bailout 0         // never cut a ray short by its weight (lancer has no such cut-off)
  ambient_light 0       // no ambient term anywhere
}

// No ambient, no specular highlight, and Lambertian diffuse with weight 1 (brilliance 1 is
// cos-weighted). POV's diffuse has no 1/pi, so the lights below carry that factor.
#default { finish { ambient 0 emission 0 diffuse 1 brilliance 1 specular 0 phong 0 } }

// ---------------------------------------------------------------------------------------------
// Camera. lancer: perspective, origin [0,0,3.9], target [0,0,0], up +y, fov 39.3 degrees along
// the smaller image axis. The image is square (400x400), so POV's horizontal `angle` is that
// same fov, with `right x` (aspect ratio 1; a positive x means left-handed).
camera {
  perspective
  location <0, 0, -3.9>
  look_at  <0, 0, 0>
  right x
  up y
  angle 39.3
}

// ---------------------------------------------------------------------------------------------
// Materials (cornell.toml [materials.*]).
#declare M_White = texture { pigment { rgb <0.725, 0.71, 0.68> } }
#declare M_Red   = texture { pigment { rgb <0.63, 0.065, 0.05> } }
#declare M_Green = texture { pigment { rgb <0.14, 0.45, 0.091> } }

// mirror, reflectance 0.95: a perfect specular reflection and no diffuse at all.
#declare M_Mirror = texture {
  pigment { rgb 0 }
  finish { diffuse 0 reflection { rgb <0.95, 0.95, 0.95> } }
}

// dielectric, ior 1.5: the full Whitted split. Each hit traces a reflected ray weighted by Fresnel
// (conserve_energy takes that weight away from the refracted ray) and a refracted ray.
// filter 1 with a white pigment transmits everything. The ior is in the interior (see the sphere).
#declare M_Glass = texture {
  pigment { rgbf <1, 1, 1, 1> }
  finish { diffuse 0 reflection { 0, 1 fresnel on } conserve_energy }
}

// phong: diffuse [0.15,0.3,0.55], specular [0.4,0.4,0.4], exponent 60.
#declare M_Shiny = texture {
  pigment { rgb <0.15, 0.3, 0.55> }
  finish { diffuse 1 phong 0.4 phong_size 60 }
}

// ---------------------------------------------------------------------------------------------
// Lights. lancer's lights fall off as 1/d^2. POV-Ray 3.7 scales a light by
// 2 / (1 + (d / fade_distance)^fade_power), and not at all when fade_distance is 0, so with
// FadeD = 0.001 and fade_power 2 it is 2 FadeD^2 / d^2 within (FadeD/d)^2 < 1e-5 here, and each
// colour divides the 2 FadeD^2 out again. (Before 2026-12-12 this file used fade_distance 0,
// i.e. no falloff: brighter than lancer, timings unaffected.)
// The colours carry lancer's 1/pi of the Lambertian BRDF:
//   point light: intensity 0.6 W/sr                     -> rgb 0.6/pi
//   area light:  radiance L = [17,12,4] times area A = 0.5*0.4 -> rgb L*A/pi
//                (POV divides an area light's colour among its n*m sub-lights)

// Point light, lancer position [-0.3, 0.6, 0.6]. One shadow ray per shading point, as in lancer.
#declare FadeD = 0.001;
light_source {
  <-0.3, 0.6, -0.6>
  rgb 0.6 / pi / (2 * FadeD * FadeD)
  fade_distance FadeD fade_power 2
}

// Area light: the emitting rectangle 0.5 (x) by 0.4 (z) at y = 0.99, facing down.
//
// Difference in work: lancer's Whitted integrator takes ONE light sample (one shadow ray) on the
// emitter per shading point per camera sample (light_samples = 1). POV samples an area light as an
// AREA_N x AREA_N grid of point lights, i.e. AREA_N^2 shadow rays per shading point:
//   AREA_N = 2 (default): the smallest grid that gives soft shadows. The 2x2 points are jittered,
//            each inside its own quarter of the rectangle (stratified, 4 shadow rays).
//   AREA_N = 1: a single shadow ray, which matches lancer's count. POV cannot jitter a 1x1 light,
//            so that sample is always the centre and the shadows are hard.
// POV puts the grid's end points at +-axis/2 and jitters each by +-1/2 cell, so the samples cover
// axis*N/(N-1). The axes are shortened by (N-1)/N so that the samples cover exactly 0.5 x 0.4.
// `adaptive` is left out: every grid point is traced, and with a 2x2 grid adaptive could not
// save anything anyway.
// The spotlight (radius = falloff = 90 degrees, tightness 1) multiplies the light by cos(angle to
// -y). That makes the emitter Lambertian and one-sided, as in lancer. Without it the area light would be a
// bare array of point lights that also lights the ceiling. POV works out the shading (N.L, the
// distance and that cosine) once, towards the light's centre. Only the shadow rays are spread
// over the grid.
#ifndef (AREA_N) #declare AREA_N = 2; #end
#if (AREA_N > 1)
  #declare AreaScale = (AREA_N - 1) / AREA_N;
#else
  #declare AreaScale = 1;
#end
light_source {
  <0, 0.99, 0>
  rgb <17, 12, 4> * (0.5 * 0.4) / pi / (2 * FadeD * FadeD)
  area_light <0.5 * AreaScale, 0, 0>, <0, 0, 0.4 * AreaScale>, AREA_N, AREA_N
  jitter
  spotlight point_at <0, -1, 0> radius 90 falloff 90 tightness 1
  fade_distance FadeD fade_power 2
}

// ---------------------------------------------------------------------------------------------
// Shapes. lancer's `rectangle` is [-1,1]^2 in z = 0 (one quad). The nearest POV primitive is a
// 4-vertex polygon. Here it is written out with the to_world transforms already applied (and z
// negated). lancer's `cube` is [-1,1]^3, which is box { -1, 1 } in POV.

// Floor (y = -1).
polygon { 5, <-1, -1, -1>, <1, -1, -1>, <1, -1, 1>, <-1, -1, 1>, <-1, -1, -1> texture { M_White } }
// Ceiling (y = 1).
polygon { 5, <-1, 1, -1>, <1, 1, -1>, <1, 1, 1>, <-1, 1, 1>, <-1, 1, -1> texture { M_White } }
// Back wall (lancer z = -1 -> POV z = +1).
polygon { 5, <-1, -1, 1>, <1, -1, 1>, <1, 1, 1>, <-1, 1, 1>, <-1, -1, 1> texture { M_White } }
// Left wall (x = -1), red.
polygon { 5, <-1, -1, -1>, <-1, 1, -1>, <-1, 1, 1>, <-1, -1, 1>, <-1, -1, -1> texture { M_Red } }
// Right wall (x = 1), green.
polygon { 5, <1, -1, -1>, <1, 1, -1>, <1, 1, 1>, <1, -1, 1>, <1, -1, -1> texture { M_Green } }

// The visible emitter: lancer's emissive rectangle (material white, emission [17,12,4]),
// x in [-0.25,0.25], z in [-0.2,0.2], y = 0.99. It is what the camera and mirror/glass rays see.
// no_shadow: it must not block the area light that stands for it. (The real light source is the
// light_source above. In lancer the shadow ray aims at this very rectangle.)
polygon {
  5, <-0.25, 0.99, -0.2>, <0.25, 0.99, -0.2>, <0.25, 0.99, 0.2>, <-0.25, 0.99, 0.2>, <-0.25, 0.99, -0.2>
  texture { M_White finish { emission rgb <17, 12, 4> } }
  no_shadow
}

// Mirror sphere, lancer center [-0.42, -0.65, -0.3].
sphere { <-0.42, -0.65, 0.3>, 0.35 texture { M_Mirror } }

// Glass sphere, lancer center [0.45, -0.65, 0.35].
sphere { <0.45, -0.65, -0.35>, 0.35 texture { M_Glass } interior { ior 1.5 } }

// Blue Phong cube: scale 0.17, rotate 30 degrees about +y (right-handed), translate
// [0.12, -0.83, -0.62]. Under the z mirror the y rotation changes sign.
box {
  <-1, -1, -1>, <1, 1, 1>
  texture { M_Shiny }
  scale 0.17
  rotate <0, -30, 0>
  translate <0.12, -0.83, 0.62>
}
